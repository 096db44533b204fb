"""Make the test helpers (``vortex_lattice``) and the source tree importable."""

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "src"))


import pytest  # noqa: E402


@pytest.fixture(scope="session")
def synthetic_database(tmp_path_factory):
    """A small ARES-C aero database built from thin-airfoil polars (no NeuralFoil needed).

    Returns ``(AeroDatabase, Aircraft)``; the grid spans α −5..15°, i_w −15..0°, δa ±10°,
    θ_b −15..45°, α_tail −20..20°, δe ±20° (see tests/test_aerotable.py).
    """
    from test_aerotable import ARES, CFG, geometry_slice, polars_for, thin_airfoil_polar

    from perchpipe.aircraft import airframe as aircraft
    from perchpipe.stages import aero as aerotable
    from perchpipe.tools.io import write_parquet

    root = tmp_path_factory.mktemp("synthetic_db")
    paths = {}
    for name, a0l in (("center_body", -1.0), ("wing_root", -3.0), ("wing_tip", -2.5), ("tail", 0.0)):
        paths[name] = str(root / f"{name}.parquet")
        write_parquet(thin_airfoil_polar(name, a0l).to_frame(), paths[name], artifact="polars", config_slice={})
    cfg = {
        **CFG,
        "wingbody": {**CFG["wingbody"], "alpha_deg": {"start": -5.0, "stop": 15.0, "step": 2.5}},
        "tail": {**CFG["tail"], "alpha_deg": {"start": -20.0, "stop": 20.0, "step": 2.5}},
    }
    tables = {}
    for component in aerotable.COMPONENTS:
        shard = root / f"{component}_1-of-1.parquet"
        aerotable.run_shard(
            component=component,
            scatteritem="1-of-1",
            cfg=cfg,
            geometry=geometry_slice(component),
            polars=polars_for(component, paths),
            output=str(shard),
        )
        tables[component] = str(root / f"{component}.parquet")
        aerotable.gather(
            component=component,
            inputs=[str(shard)],
            cfg=cfg,
            geometry=geometry_slice(component),
            output=tables[component],
        )
    return aerotable.read_database(tables["wingbody"], tables["tail"]), aircraft.aircraft_from_mapping(ARES)


@pytest.fixture(scope="session")
def model(synthetic_database):
    """The ARES-C loads model on the synthetic database, c.g. placed for the static margin."""
    from perchpipe.aircraft import loads as aircraft_loads

    database, aircraft = synthetic_database
    return aircraft_loads.AircraftModel.build(aircraft, database)
