"""What the engine keeps of each launch's output samples: the full histories, or running
statistics over the analysis window and a decimated series for spectra (bounded memory)."""

from __future__ import annotations

import math

import numpy as np

from . import layout

# Output channels summarised in statistics mode, and their names in the Dataset.
STATISTIC_CHANNELS = {
    "surge": layout.O_SURGE,
    "top_slope": layout.O_TOP_SLOPE,
    "hydrodynamic_force": layout.O_HYDRODYNAMIC_FORCE,
    "surge_velocity": layout.O_SURGE_VELOCITY,
}


class HistoryCollector:
    """Keeps every sample: (row, sample, output)."""

    def __init__(self, packed, dtype=np.float64):
        self.samples = np.full((packed.n_rows, packed.n_samples, layout.N_OUTPUT), np.nan, dtype=dtype)

    def add(self, start: int, stop: int, chunk: np.ndarray):
        self.samples[:, start:stop] = chunk


class StatisticsCollector:
    """Running mean, standard deviation, minimum and maximum of each channel over the samples
    from ``spinup`` on (Chan et al.'s pairwise update, one launch at a time), the first
    non-finite sample of each row, and every ``stride``-th sample of surge and top slope from
    ``spinup`` on, for spectral analysis."""

    def __init__(self, packed, spinup: float, spectral_interval: float):
        rows = packed.n_rows
        interval = packed.history_interval
        self.first = int(math.ceil(spinup / interval - 1e-9))
        if self.first >= packed.n_samples:
            raise ValueError("spinup leaves no samples to analyse")
        self.stride = max(1, int(round(spectral_interval / interval)))
        self.n_decimated = len(range(self.first, packed.n_samples, self.stride))
        self.decimated_times = (self.first + self.stride * np.arange(self.n_decimated)) * interval
        self.channels = list(STATISTIC_CHANNELS.values())
        shape = (rows, len(self.channels))
        self.count = 0
        self.mean = np.zeros(shape)
        self.m2 = np.zeros(shape)
        self.minimum = np.full(shape, np.inf)
        self.maximum = np.full(shape, -np.inf)
        self.decimated = np.full((rows, self.n_decimated, 2), np.nan)
        self.first_bad = np.full(rows, -1, dtype=np.int64)

    def add(self, start: int, stop: int, chunk: np.ndarray):
        bad = ~np.isfinite(chunk[:, :, layout.O_SURGE])
        new_bad = (self.first_bad < 0) & bad.any(axis=1)
        self.first_bad[new_bad] = start + np.argmax(bad[new_bad], axis=1)
        begin = max(start, self.first)
        if begin >= stop:
            return
        values = chunk[:, begin - start : stop - start][:, :, self.channels]
        n_new = values.shape[1]
        mean_new = values.mean(axis=1)
        m2_new = ((values - mean_new[:, None, :]) ** 2).sum(axis=1)
        total = self.count + n_new
        delta = mean_new - self.mean
        self.mean = self.mean + delta * (n_new / total)
        self.m2 = self.m2 + m2_new + delta**2 * (self.count * n_new / total)
        self.count = total
        self.minimum = np.minimum(self.minimum, values.min(axis=1))
        self.maximum = np.maximum(self.maximum, values.max(axis=1))
        offset = (-(begin - self.first)) % self.stride
        picks = np.arange(begin + offset, stop, self.stride)
        if picks.size:
            slots = (picks - self.first) // self.stride
            self.decimated[:, slots, 0] = chunk[:, picks - start, layout.O_SURGE]
            self.decimated[:, slots, 1] = chunk[:, picks - start, layout.O_TOP_SLOPE]

    @property
    def std(self) -> np.ndarray:
        return np.sqrt(self.m2 / max(self.count - 1, 1))
