import dataclasses

import pytest

import tlp_ti


@pytest.fixture(scope="session", autouse=True)
def taichi_cpu():
    tlp_ti.init(arch="cpu")
    yield


def still_water(case: tlp_ti.Case, *, tether_drag: bool = False, platform_drag: bool = False) -> tlp_ti.Case:
    """``case`` with no wave, no current and, unless asked for, no drag anywhere."""
    elements = case.platform.elements
    if not platform_drag:
        elements = tuple(dataclasses.replace(e, drag_coefficient=0.0) for e in elements)
    values = {"sea.wave_height": 0.0, "current.surface_speed": 0.0, "current.keel_speed": 0.0}
    if not tether_drag:
        values["tether.drag_coefficient"] = 0.0
    case = case.with_values(values)
    return dataclasses.replace(case, platform=dataclasses.replace(case.platform, elements=elements))
