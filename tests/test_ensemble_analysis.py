"""Random-sea analysis on a small real ensemble: per-case statistics, grouping, extremes."""

import numpy as np
import pytest

import tlp_ti
from tlp_ti.analysis import ensemble_statistics, parameter_combinations, random_sea_statistics


@pytest.fixture(scope="module")
def ensemble():
    cases = [
        tlp_ti.paper_case(
            **{
                "sea.spectrum": "jonswap",
                "sea.realization": realization,
                "tether.length": length,
                "solver.node_spacing": 20.0,
                "sea.water_depth": length + 100.0,
            }
        )
        for length in (300.0, 900.0)
        for realization in range(4)
    ]
    statistics = tlp_ti.simulate(cases, duration=900.0, history_interval=0.5, history=False, spinup=150.0)
    return statistics, random_sea_statistics(statistics)


def test_per_case_statistics_follow_their_definitions(ensemble):
    statistics, per_case = ensemble
    curved = statistics.sel(model="curved")
    np.testing.assert_allclose(per_case.amplification, curved.top_slope_std / (curved.surge_std / curved.tether_length))
    np.testing.assert_allclose(
        per_case.amplification_vs_straight,
        statistics.restoring_force_std.sel(model="curved") / statistics.restoring_force_std.sel(model="straight"),
    )
    assert per_case.status.values.tolist() == [0] * 8
    # the restoring force leads the surge (energy balance), by less than half a period
    assert np.all((per_case.phase_lead > 0) & (per_case.phase_lead < 0.5))
    assert np.all(per_case.lag_seconds > 0)
    # curvature matters more in deeper water
    shallow, deep = per_case.amplification.values[:4], per_case.amplification.values[4:]
    assert deep.min() > shallow.max()


def test_history_and_statistics_datasets_give_the_same_per_case_statistics():
    case = tlp_ti.paper_case(**{"sea.spectrum": "jonswap", "solver.nodes": 30})
    histories = tlp_ti.simulate([case], duration=400.0, history_interval=0.5)
    statistics = tlp_ti.simulate([case], duration=400.0, history_interval=0.5, history=False, spinup=100.0, spectral_interval=0.5)
    a = random_sea_statistics(histories, spinup=100.0)
    b = random_sea_statistics(statistics)
    for name in ("amplification", "amplification_vs_straight", "phase_lead", "lag_seconds", "surge_std"):
        np.testing.assert_allclose(a[name], b[name], rtol=1e-9, err_msg=name)


def test_cases_are_grouped_by_everything_but_the_realization(ensemble):
    _, per_case = ensemble
    index, combinations = parameter_combinations(per_case)
    assert index.tolist() == [0, 0, 0, 0, 1, 1, 1, 1]
    assert combinations.tether_length.values.tolist() == [300.0, 900.0]
    assert "sea_realization" not in combinations.coords


def test_ensemble_extremes_and_confidence_intervals(ensemble):
    _, per_case = ensemble
    capacity = float(per_case.restoring_force_max.sel(model="curved").mean())
    result = ensemble_statistics(per_case, capacity=capacity)
    assert result.realizations.values.tolist() == [4, 4]
    for combination in range(2):
        values = per_case.amplification.values[4 * combination : 4 * combination + 4]
        assert float(result.amplification[combination]) == pytest.approx(values.mean())
        assert float(result.amplification_low[combination]) <= values.mean() <= float(result.amplification_high[combination])
    maxima = result.restoring_force_max_most_probable_maximum.sel(model="curved")
    assert np.all(np.isfinite(maxima))
    probability = result.restoring_force_max_exceedance_probability.sel(model="curved")
    assert np.all((probability >= 0) & (probability <= 1))
    assert float(result.restoring_force_max_fractile_maximum.sel(model="curved")[0]) > float(maxima[0])
    for name in result.data_vars:
        assert result[name].attrs["long_name"], name


def test_surge_to_slope_transfer_function(ensemble):
    from tlp_ti.analysis import surge_to_slope_transfer

    statistics, per_case = ensemble
    transfer = surge_to_slope_transfer(statistics)
    assert set(transfer.data_vars) >= {"gain", "phase", "coherence"}
    assert transfer.gain.dims == ("case", "frequency")
    # at the sea's peak frequency the slope follows the surge coherently, amplified, and leads it
    peak = transfer.sel(frequency=1 / 14.0, method="nearest")
    assert np.all(peak.coherence > 0.9)
    assert np.all(peak.phase > 0)
    deep = peak.isel(case=slice(4, None))
    assert np.all(deep.gain > 1.5)
