"""Every key of a campaign's [site] section and every option of ``tlp-ti site``, with NaN,
infinities, zero, a negative, 1e30, 1e-30, a string, an empty string, a list, a nested list, a
boolean and a plain number: accepted where the tables below say so, otherwise a named error
(exit code 2, nothing written). Never a traceback."""

import math
from pathlib import Path

import pytest

from tlp_ti.campaigns import CampaignError, load_campaign
from tlp_ti.cli import main

SITE_A = Path(__file__).resolve().parents[1] / "studies" / "data" / "ec_benchmark_A.txt.gz"
# The sweeps below read and fit a record for every value (twice where it is refused: load_campaign,
# then the run command): the first year of dataset A (1996), a tenth of its rows, which every key
# and option accepts or refuses as the whole record, naming the same key.
SITE_YEAR = "ec_benchmark_A_1996.txt.gz"

# label: (TOML text, command-line text)
VALUES = {
    "nan": ("nan", "nan"),
    "inf": ("inf", "inf"),
    "-inf": ("-inf", "-inf"),
    "zero": ("0", "0"),
    "negative": ("-1", "-1"),
    "huge": ("1e30", "1e30"),
    "tiny": ("1e-30", "1e-30"),
    "text": ('"abc"', "abc"),
    "empty": ('""', ""),
    "list": ("[1, 2]", "[1, 2]"),
    "nested": ("[[1, 2]]", "[[1, 2]]"),
    "bool": ("true", "true"),
    "number": ("3", "3"),
}

BASE = {
    "file": f'"{SITE_YEAR}"',
    "method": '"both"',
    "return_periods": "[100.0]",
    "seeds": "3",
    "height_step": "4.0",
    "period_step": "4.0",
    "relative_left_out": "0.9",
    "contour_points": "2",
}
# Values each key accepts, on top of the base section above.
ACCEPTS = {
    "file": set(),
    "scatter": set(),  # beside a file: one of the two
    "model": set(),
    "state_duration": {"number", "tiny"},  # hours; a tiny duration makes every return period refused below
    "return_periods": {"list"},
    "method": set(),
    "seeds": {"number"},
    "height_step": {"number"},
    "period_step": {"number"},
    "relative_left_out": {"tiny"},
    "contour_method": set(),
    "contour_points": {"number"},
    "gamma": {"number"},
    "steepness_limit": set(),  # a name ("dnv", "none") or a steepness in [1/200, 1/7]: none of these
    "steepness_handling": set(),  # "move" or "cut"
    "record_bootstrap": set(),  # an integer of at least 20 refits
    "bootstrap_block": {"number"},  # "month", "year" or days: 3 days, not 1e-30 (shorter than a state) nor 1e30
    "wind_step": set(),  # only with a joint model of wind and waves, which this record (no wind) cannot have
}
# A tiny state duration with a 100-year return period, or a tiny left-out fraction, is below what
# float64 quantiles resolve: refused, the first by naming the return period it cannot serve.
REFUSED_AFTER_ALL = {("state_duration", "tiny"), ("relative_left_out", "tiny")}
NAMED = {("state_duration", "tiny"): "site.return_period"}


def campaign_text(key, value):
    section = dict(BASE)
    section[key] = value
    lines = "\n".join(f"{k} = {v}" for k, v in section.items())
    return (
        '[campaign]\nname = "fuzz"\nduration = 300.0\nspinup = 100.0\n\n[tether]\nlength = 300.0\n\n'
        f"[solver]\nnode_spacing = 25.0\n\n[site]\n{lines}\n"
    )


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    import gzip

    folder = tmp_path_factory.mktemp("site_fuzz")
    header, *rows = gzip.decompress(SITE_A.read_bytes()).decode().splitlines()
    year = [row for row in rows if row.startswith("1996-")]
    assert len(year) > 8000  # hourly, the whole year
    (folder / SITE_YEAR).write_bytes(gzip.compress(("\n".join([header, *year]) + "\n").encode()))
    return folder


def test_the_table_covers_every_site_key():
    from tlp_ti.campaigns.config import SITE_KEYS

    assert set(ACCEPTS) == set(SITE_KEYS)


@pytest.mark.parametrize("key", sorted(ACCEPTS))
@pytest.mark.slow
def test_every_site_key_with_every_kind_of_value(folder, key, capsys):
    for label, (toml, _) in VALUES.items():
        path = folder / f"{key}-{label}.toml"
        path.write_text(campaign_text(key, toml))
        accepted = label in ACCEPTS[key] and (key, label) not in REFUSED_AFTER_ALL
        if accepted:
            campaign = load_campaign(path)
            assert campaign.site is not None and campaign.n_cases > 0, (key, label)
            continue
        with pytest.raises(CampaignError) as error:
            load_campaign(path)
        message = str(error.value)
        named = NAMED.get((key, label), "site file" if key == "file" else f"site.{key}")
        assert path.name in message and named in message, (key, label, message)
        out = folder / f"out-{key}-{label}"
        assert main(["run", str(path), "-o", str(out), "--no-progress"]) == 2, (key, label)
        assert not out.exists(), (key, label)
    capsys.readouterr()


OPTIONS = {
    "--model": set(),
    "--return-period": {"number"},
    "--state-duration": set(),
    "--method": set(),
    "--points": set(),  # 3 points are too few (at least 8)
    "--steepness-limit": set(),
}


@pytest.mark.parametrize("option", sorted(OPTIONS))
@pytest.mark.slow
def test_every_site_command_option_with_every_kind_of_value(folder, tmp_path, option, capsys):
    for label, (_, text) in VALUES.items():
        out = tmp_path / f"{option.strip('-')}-{label}"
        try:
            code = main(["site", str(folder / SITE_YEAR), "-o", str(out), f"{option}={text}"])
        except SystemExit as exit_:  # argparse's own refusal of a value it cannot parse
            code = exit_.code
        if label in OPTIONS[option]:
            assert code == 0 and (out / "site.nc").exists(), (option, label)
            continue
        assert code == 2, (option, label)
        assert not out.exists(), (option, label)
        error = capsys.readouterr().err
        assert "error" in error and "Traceback" not in error, (option, label)


def test_nan_and_inf_return_periods_are_named():
    from tlp_ti.errors import ParameterError
    from tlp_ti.reliability import site

    for value in (math.nan, math.inf, -1.0, 0.0, 1e-30, 1e30):
        with pytest.raises(ParameterError, match="return_period"):
            site.exceedance_probability(value, 1.0)


def _record_variants(folder):
    """A real record's first 3000 hours, and the same made unreadable in the ways a record is
    commonly misread: columns swapped, every row twice, separators mixed, the archive cut short."""
    import gzip

    lines = gzip.decompress(SITE_A.read_bytes()).decode().splitlines()[:3001]
    header, rows = lines[0], lines[1:]
    swapped = [";".join([row.split(";")[0], row.split(";")[2], row.split(";")[1]]) for row in rows]
    texts = {
        "swapped": [header, *swapped],
        "twice": [header, *(row for row in rows for _ in (0, 1))],
        "mixed": [header, *(row.replace(";", ",") if index % 2 else row for index, row in enumerate(rows))],
    }
    for name, text in texts.items():
        (folder / f"{name}.txt").write_text("\n".join(text) + "\n")
    packed = gzip.compress(("\n".join(lines) + "\n").encode())
    (folder / "cut.txt.gz").write_bytes(packed[: len(packed) // 2])
    return {"swapped": "swapped", "twice": "repeated times", "mixed": "unreadable", "cut": "gzip"}


def test_a_misreadable_site_record_in_a_campaign_is_named_and_nothing_runs(folder, capsys):
    for name, named in _record_variants(folder).items():
        record = f"{name}.txt.gz" if name == "cut" else f"{name}.txt"
        path = folder / f"record-{name}.toml"
        path.write_text(campaign_text("file", f'"{record}"'))
        with pytest.raises(CampaignError) as error:
            load_campaign(path)
        message = str(error.value)
        assert path.name in message and record in message and "site file" in message and named in message, (name, message)
        out = folder / f"out-record-{name}"
        assert main(["run", str(path), "-o", str(out), "--no-progress"]) == 2, name
        assert not out.exists(), name
        assert "Traceback" not in capsys.readouterr().err
