"""hevsize: a Python client of the hevsize sizing service (hevsize.v1.SizingService).

    import hevsize
    c = hevsize.Client("127.0.0.1:50051")
    study = c.submit({"cycles": [{"name": "builtin"}], "doeSize": 8})
    for event in c.watch(study.id):
        print(event.progress.done, event.progress.best_l_per_100km)
    df = c.evaluations(study.id).to_pandas()      # one row per evaluation
    hevsize.plot_effects_pareto(c.get(study.id), "fig5.png")

The wire types are the generated protobuf classes of proto/hevsize/v1/
(hevsize.v1.sizing_service_pb2, generated at build time into
build/client/python/hevsize/v1/ with hevsize/_version.py); dicts are their
proto3 JSON form, the schema of the C++ client `hevsize`. hevsize.__version__
is the release (project(VERSION), as `hevsize --version` prints it).
Installing: `pip install --no-build-isolation --no-index client/python`
(docs/tutorial/from-python.md).
"""

import pkgutil as _pkgutil

# The generated stubs (hevsize/v1/) live in the build tree, this package in
# the source tree: merge every `hevsize` directory on sys.path.
__path__ = _pkgutil.extend_path(__path__, __name__)

from hevsize.client import (  # noqa: E402
    BASELINE_DESIGN,
    DESIGN_VARIABLES,
    EVALUATION_COLUMNS,
    Client,
    Evaluations,
    Lookup,
    RpcError,
    TRAJECTORY_COLUMNS,
    trajectory_to_pandas,
)
from hevsize._version import __version__  # noqa: E402  (generated with the stubs: project(VERSION))
from hevsize.plots import (  # noqa: E402
    plot_cost_front,
    plot_drive_cycle,
    plot_effects_pareto,
    plot_fuel_map,
    plot_gear_shifts,
    plot_operating_points,
)

__all__ = [
    "__version__",
    "BASELINE_DESIGN",
    "DESIGN_VARIABLES",
    "EVALUATION_COLUMNS",
    "Client",
    "Evaluations",
    "RpcError",
    "TRAJECTORY_COLUMNS",
    "trajectory_to_pandas",
    "plot_cost_front",
    "plot_drive_cycle",
    "plot_effects_pareto",
    "plot_fuel_map",
    "plot_gear_shifts",
    "plot_operating_points",
]
