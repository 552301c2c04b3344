"""A thin client of hevsize.v1.SizingService.

Client(target="127.0.0.1:50051", timeout=30.0) opens an insecure channel (the
server listens on loopback by default). Every unary call has a deadline of
`timeout` seconds per try and is retried on UNAVAILABLE and DEADLINE_EXCEEDED
(3 tries, 0.5 s and 1 s apart), like the C++ client: every RPC of the service
is safe to retry (SubmitStudy carries a request id). WatchStudy has no
deadline. A failed call raises RpcError (code, details).

Inputs that are messages take either the generated class or its proto3 JSON
form as a dict (json_format.ParseDict; lowerCamelCase or proto field names,
enums by name; an unknown field raises ValueError naming it). Replies are the
generated classes (hevsize.v1.sizing_service_pb2).

Thread safety: a Client may be shared by threads (gRPC channels and stubs
are); an Evaluations object and a watch() iterator are for one thread.
"""

from __future__ import annotations

import math
import time
import uuid
from typing import Any, Dict, Iterator, List, Mapping, Optional, Sequence, Union

from google.protobuf import json_format
import grpc

try:
    from hevsize.v1 import design_pb2, sizing_service_pb2 as pb, sizing_service_pb2_grpc as pb_grpc
except ImportError as e:  # pragma: no cover - a build/PYTHONPATH problem
    raise ImportError(
        "hevsize: the generated stubs hevsize.v1.*_pb2 are not importable (%s); build the CMake target "
        "hevsize_python and put build/client/python and client/python on PYTHONPATH" % e
    ) from e

# The 8 design variables, in proto order (design.proto; model spec section 7).
DESIGN_VARIABLES = ("mot_tor", "mot_spd", "motorp", "vdscale", "sscale", "bat_num", "bat_ah", "i0")
# The baseline truck (every scale 1, final drive 4.769); evaluate() fills
# variables a design dict leaves out from it.
BASELINE_DESIGN = {"mot_tor": 1.0, "mot_spd": 1.0, "motorp": 1.0, "vdscale": 1.0, "sscale": 1.0,
                   "bat_num": 1.0, "bat_ah": 1.0, "i0": 4.769}

# The one evaluations table (docs/reference/tables.md): the columns of
# Evaluations.to_pandas(), in order. It mirrors api::EvaluationColumns()
# (api/evaluation_table.h), which `hevsize export --csv`, `hevsize-engine
# study --out` and the dashboard write; a CTest compares them.
MASS_COLUMNS = ("vehicle_mass_kg", "battery_kg", "motor_kg", "inverter_kg", "engine_kg")
COST_COLUMNS = ("battery_usd", "motor_usd", "engine_usd", "retail_usd", "tco_usd", "fuel_cost_usd")
WEAR_COLUMNS = ("battery_life_km", "battery_life_years", "battery_damage_per_100km", "peak_c_rate", "rms_c_rate",
                "equivalent_full_cycles", "battery_replacements", "replacement_net_usd")
CONSTRAINT_COLUMNS = ("c_doh", "c_top_speed", "c_accel", "c_grade", "c_cycle")
EVALUATION_COLUMNS = (DESIGN_VARIABLES + ("status", "objective", "l_per_100km", "fuel_g") + MASS_COLUMNS +
                      COST_COLUMNS + WEAR_COLUMNS + CONSTRAINT_COLUMNS + ("violations", "phase", "iteration", "grid_error_g", "key",
                                                            "cache_hit"))
# The one trajectory table (api::TrajectoryColumns()): trajectory_to_pandas().
TRAJECTORY_COLUMNS = ("stage", "time_s", "speed_mps", "gear", "shift", "soc", "input_speed_rad_s", "input_torque_nm",
                      "engine_speed_rad_s", "engine_torque_nm", "motor_torque_nm", "brake_torque_nm",
                      "battery_power_w", "battery_current_a", "fuel_rate_g_s")

# The accepted forms of the inputs (proto3 JSON dicts or the generated classes).
DesignLike = Union[Mapping[str, float], "design_pb2.DesignVariables"]
CyclesLike = Union[None, str, Mapping[str, Any], "pb.CycleRef", Sequence[Union[str, Mapping[str, Any], "pb.CycleRef"]]]
MessageLike = Union[Mapping[str, Any], str, bytes, Any]

_UNARY_TRIES = 3
_RETRY_DELAYS_S = (0.5, 1.0)
_RETRYABLE = (grpc.StatusCode.UNAVAILABLE, grpc.StatusCode.DEADLINE_EXCEEDED)
# Codes after which a watch reconnects (with its last sequence number).
_WATCH_RECONNECTABLE = (grpc.StatusCode.UNAVAILABLE, grpc.StatusCode.CANCELLED, grpc.StatusCode.ABORTED,
                        grpc.StatusCode.RESOURCE_EXHAUSTED, grpc.StatusCode.DEADLINE_EXCEEDED)
_FINISHED_STATES = (pb.STUDY_STATE_SUCCEEDED, pb.STUDY_STATE_FAILED, pb.STUDY_STATE_CANCELLED)
_MAX_RECEIVE_BYTES = 64 << 20  # replies up to 64 MiB (trajectories, pages)
_MAX_PAGE_SIZE = 1000          # ListEvaluationsRequest.page_size
_LOOKUP_BATCH = 1000           # designs per LookupDesignsRequest (the server allows 10000)


class RpcError(Exception):
    """A call the server answered with an error (or that could not reach it).

    code: grpc.StatusCode; details: the server's message (names the field and
    the bound for INVALID_ARGUMENT). str(): "CODE: details".
    """

    def __init__(self, code: grpc.StatusCode, details: Optional[str]) -> None:
        self.code = code
        self.details = details or ""
        super().__init__("%s: %s" % (code.name, self.details) if self.details else code.name)


def _message(value, cls, what):
    """`value` (a `cls`, a proto3 JSON dict or JSON text) as a new `cls`."""
    if isinstance(value, cls):
        out = cls()
        out.CopyFrom(value)
        return out
    try:
        if isinstance(value, dict):
            return json_format.ParseDict(value, cls())
        if isinstance(value, (str, bytes)):
            return json_format.Parse(value, cls())
    except json_format.ParseError as e:
        raise ValueError("%s: %s" % (what, e)) from e
    raise TypeError("%s: expected a dict or %s, got %s" % (what, cls.DESCRIPTOR.full_name, type(value).__name__))


def _design(value):
    """A DesignVariables from a message or a dict over the baseline."""
    if isinstance(value, design_pb2.DesignVariables):
        return _message(value, design_pb2.DesignVariables, "design")
    if isinstance(value, dict):
        merged = dict(BASELINE_DESIGN)
        merged.update(value)
        return _message(merged, design_pb2.DesignVariables, "design")
    raise TypeError("design: expected a dict or hevsize.v1.DesignVariables, got %s" % type(value).__name__)


def _cycles(value):
    """CycleRefs from None (the server's default), a name, or a list of names/dicts/CycleRefs."""
    if value is None:
        return []
    if isinstance(value, (str, dict, pb.CycleRef)):
        value = [value]
    out = []
    for i, c in enumerate(value):
        out.append(pb.CycleRef(name=c) if isinstance(c, str) else _message(c, pb.CycleRef, "cycles[%d]" % i))
    return out


def _model(value):
    if isinstance(value, str):
        return pb.ModelSelection(profile=value)
    return _message(value, pb.ModelSelection, "model")


def _set_context(request, cycles, dp, model, cost):
    """The cycles, DP grid, model and prices of an EvaluateDesign or LookupDesigns request."""
    request.cycles.extend(_cycles(cycles))
    if dp is not None:
        request.dp.CopyFrom(_message(dp, pb.DpSettings, "dp"))
    if model is not None:
        request.model.CopyFrom(_model(model))
    if cost is not None:
        request.cost.CopyFrom(_message(cost, pb.CostSettings, "cost"))


class Client:
    """A connection to one hevsize server."""

    def __init__(self, target: str = "127.0.0.1:50051", timeout: float = 30.0) -> None:
        """target: "HOST:PORT" (gRPC target syntax); timeout: seconds per unary try (> 0)."""
        if not (isinstance(timeout, (int, float)) and timeout > 0 and math.isfinite(timeout)):
            raise ValueError("timeout = %r must be a finite number of seconds > 0" % (timeout,))
        self.target = target
        self.timeout = float(timeout)
        self._channel = grpc.insecure_channel(target, options=[
            ("grpc.max_receive_message_length", _MAX_RECEIVE_BYTES),
            # Detect a dead connection under a long, quiet watch stream; servers
            # refuse pings more often than every 5 min by default.
            ("grpc.keepalive_time_ms", 6 * 60 * 1000),
            ("grpc.keepalive_timeout_ms", 20 * 1000),
            ("grpc.http2.max_pings_without_data", 0),
        ])
        self._stub = pb_grpc.SizingServiceStub(self._channel)

    def close(self) -> None:
        """Closes the channel (also on leaving a `with Client(...)` block)."""
        self._channel.close()

    def __enter__(self) -> "Client":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def _call(self, method, request):
        for attempt in range(1, _UNARY_TRIES + 1):
            try:
                return getattr(self._stub, method)(request, timeout=self.timeout)
            except grpc.RpcError as e:
                if e.code() not in _RETRYABLE or attempt == _UNARY_TRIES:
                    raise RpcError(e.code(), e.details()) from None
                time.sleep(_RETRY_DELAYS_S[attempt - 1])
        raise AssertionError("unreachable")

    # ---- studies ----

    def submit(self, spec: MessageLike, request_id: Optional[str] = None) -> pb.Study:
        """Queues a study; returns its Study (state QUEUED or later).

        spec: a StudySpec or its proto3 JSON dict, e.g.
          {"name": "py", "cycles": [{"name": "builtin"}], "doeSize": 8}.
        request_id: makes the call idempotent (<= 128 chars); None: a fresh
        random id, reused by this call's retries. It is an idempotency key
        of the caller's token and the spec: the same id with another spec
        raises RpcError ALREADY_EXISTS naming the first study.
        """
        request = pb.SubmitStudyRequest(request_id=request_id if request_id is not None else str(uuid.uuid4()))
        request.spec.CopyFrom(_message(spec, pb.StudySpec, "spec"))
        return self._call("SubmitStudy", request)

    def get(self, study_id: str, view: str = "full") -> pb.Study:
        """The Study with its progress; a finished one carries `result` (StudyResult).

        view: "full" (the whole result) or "summary" (the result without its
        per-evaluation lists `evaluations` and `iterations`: the same cost at
        any study size).
        """
        views = {"full": pb.STUDY_VIEW_FULL, "summary": pb.STUDY_VIEW_SUMMARY}
        if view not in views:
            raise ValueError("view = %r is not 'full' or 'summary'" % (view,))
        return self._call("GetStudy", pb.GetStudyRequest(id=study_id, view=views[view]))

    def cancel(self, study_id: str) -> pb.Study:
        """Cancels a queued or running study (idempotent); returns it."""
        return self._call("CancelStudy", pb.CancelStudyRequest(id=study_id))

    def studies(self, state: Union[None, int, str] = None) -> List[pb.Study]:
        """Every Study, newest first (without result), paging through ListStudies.

        state: None (all), a StudyState value or its name ("STUDY_STATE_RUNNING").
        """
        if isinstance(state, str):
            state = pb.StudyState.Value(state)
        out, token = [], ""
        while True:
            r = self._call("ListStudies", pb.ListStudiesRequest(page_size=_MAX_PAGE_SIZE, page_token=token,
                                                                 state=state or 0))
            out.extend(r.studies)
            token = r.next_page_token
            if not token:
                return out

    def watch(self, study_id: str, after_sequence: int = 0, give_up_s: float = 60.0) -> Iterator[pb.StudyEvent]:
        """An iterator of the study's StudyEvents with sequence > after_sequence.

        Ends after the TYPE_FINISHED event (event.state is the final state),
        or at once when after_sequence is a finished study's last sequence.
        Resumable: pass the last sequence seen to continue. A dropped stream
        (UNAVAILABLE, CANCELLED, ABORTED, RESOURCE_EXHAUSTED, DEADLINE_EXCEEDED,
        or an end without TYPE_FINISHED) is reopened from the last sequence
        with exponential backoff (0.2 s doubling to 5 s); no event is
        yielded twice. Raises RpcError on another code (e.g. NOT_FOUND) or
        after give_up_s seconds without a new event.
        """
        last = int(after_sequence)
        backoff, last_progress = 0.2, time.monotonic()
        while True:
            call = self._stub.WatchStudy(pb.WatchStudyRequest(id=study_id, after_sequence=last))
            code, details = grpc.StatusCode.UNAVAILABLE, "the event stream ended before the study finished"
            try:
                for event in call:
                    if event.sequence <= last:
                        continue
                    last = event.sequence
                    backoff, last_progress = 0.2, time.monotonic()
                    yield event
                    if event.type == pb.StudyEvent.TYPE_FINISHED:
                        return
                ended_ok = True
            except grpc.RpcError as e:
                code, details, ended_ok = e.code(), e.details(), False
            finally:
                call.cancel()  # nothing follows TYPE_FINISHED; also when the caller stops early
            if ended_ok:
                # The stream closed without TYPE_FINISHED: resumed after the last
                # event of a finished study (done), or dropped (reconnect).
                try:
                    study = self.get(study_id)
                except RpcError as e:
                    if e.code not in _WATCH_RECONNECTABLE:
                        raise
                else:
                    if study.state in _FINISHED_STATES and study.progress.last_sequence <= last:
                        return
            if code not in _WATCH_RECONNECTABLE:
                raise RpcError(code, details)
            quiet = time.monotonic() - last_progress
            if quiet >= give_up_s:
                raise RpcError(code, "%s (no new event for %.0f s)" % (details, quiet))
            time.sleep(min(backoff, give_up_s - quiet))
            backoff = min(backoff * 2, 5.0)

    def wait(self, study_id: str) -> pb.Study:
        """Watches the study to its end; returns the finished Study (with result)."""
        for _ in self.watch(study_id):
            pass
        return self.get(study_id)

    # ---- designs ----

    def evaluate(self, design: DesignLike, cycles: CyclesLike = None, dp: Optional[MessageLike] = None,
                 model: Union[None, str, MessageLike] = None, include_trajectory: bool = False,
                 cost: Optional[MessageLike] = None) -> pb.DesignEvaluation:
        """One design's DesignEvaluation: the server's cached result or a fresh DP run.

        design: DesignVariables or a dict over BASELINE_DESIGN ({"motorp": 1.2});
        cycles: None (builtin), a name, or a list of names / {"name", "weight"};
        dp: DpSettings or dict ({"socStep": 0.01}); model: ModelSelection, dict
        or a profile name ("paper-2012"); cost: CostSettings or dict;
        include_trajectory: the per-stage trajectory of the first cycle
        (speed, gear, SOC, engine and motor torque, fuel rate).
        A fresh DP run can take longer than the default timeout.
        """
        request = pb.EvaluateDesignRequest(include_trajectory=bool(include_trajectory))
        request.design.CopyFrom(_design(design))
        _set_context(request, cycles, dp, model, cost)
        return self._call("EvaluateDesign", request)

    def evaluations(self, study_id: Optional[str] = None, feasible_only: bool = False, order_by_fuel: bool = False,
                    page_size: int = _MAX_PAGE_SIZE) -> "Evaluations":
        """The stored evaluations of a study (None: all), as an Evaluations listing.

        In evaluation order, or by ascending L/100 km with order_by_fuel;
        feasible_only keeps the OPTIMAL ones. Pages are fetched on first use.
        """
        request = pb.ListEvaluationsRequest(study_id=study_id or "", page_size=page_size,
                                            feasible_only=bool(feasible_only), order_by_fuel=bool(order_by_fuel))
        return Evaluations(self, request)

    def lookup(self, designs: Sequence[DesignLike], cycles: CyclesLike = None, dp: Optional[MessageLike] = None,
               model: Union[None, str, MessageLike] = None, cost: Optional[MessageLike] = None) -> "Lookup":
        """LookupDesigns: the stored evaluation of each design, never a DP run.

        designs: a list of DesignVariables or dicts over BASELINE_DESIGN;
        cycles, dp, model, cost as for evaluate() (the key is that of the
        cycles, grid and model; the mass and cost follow model and cost).
        Returns a Lookup: .found (one bool per design), .evaluations (one
        DesignEvaluation per design, in order: a found one with its figures, a
        missing one with its key, design, mass and cost) and to_pandas().
        """
        designs = [_design(d) for d in designs]
        found, evaluations = [], []
        for begin in range(0, len(designs), _LOOKUP_BATCH):
            request = pb.LookupDesignsRequest()
            request.designs.extend(designs[begin:begin + _LOOKUP_BATCH])
            _set_context(request, cycles, dp, model, cost)
            r = self._call("LookupDesigns", request)
            found.extend(r.found)
            evaluations.extend(r.evaluations)
        return Lookup(found, evaluations)

    def info(self) -> pb.ServerInfo:
        """GetServerInfo: version, model profile and fingerprint, limits."""
        return self._call("GetServerInfo", pb.GetServerInfoRequest())

    def cycles(self) -> List[pb.Cycle]:
        """ListCycles: the built-in, shipped and uploaded cycles (hevsize.v1.Cycle, with warnings)."""
        return list(self._call("ListCycles", pb.ListCyclesRequest()).cycles)

    def put_cycle(self, name: str, csv: Union[str, bytes]) -> pb.Cycle:
        """PutCycle: uploads CSV text (time_s,speed_mps[,grade]) as cycle `name`.

        Returns the hevsize.v1.Cycle; its `warnings` list the soft plausibility
        checks it fails (e.g. "idle share 97.5 % is above 95 %: ..."). A cycle
        the rules refuse (an idle cycle, a file in km/h, time not starting at
        0) raises RpcError INVALID_ARGUMENT naming the rule and the fix
        (docs/reference/drive-cycle-csv.md).
        """
        if isinstance(csv, bytes):
            csv = csv.decode("utf-8")
        return self._call("PutCycle", pb.PutCycleRequest(name=name, csv=csv))


class Evaluations:
    """A ListEvaluations listing: every page, fetched once on first use.

    Iterable (DesignEvaluation messages), len(), indexable; to_pandas() is a
    DataFrame with one row per evaluation and the columns EVALUATION_COLUMNS.
    """

    def __init__(self, client: Client, request: pb.ListEvaluationsRequest) -> None:
        self._client = client
        self._request = request
        self._items = None

    def _fetch(self):
        if self._items is None:
            items, request = [], pb.ListEvaluationsRequest()
            request.CopyFrom(self._request)
            while True:
                r = self._client._call("ListEvaluations", request)
                items.extend(r.evaluations)
                if not r.next_page_token:
                    break
                request.page_token = r.next_page_token
            self._items = items
        return self._items

    def __iter__(self) -> Iterator[pb.DesignEvaluation]:
        return iter(self._fetch())

    def __len__(self) -> int:
        return len(self._fetch())

    def __getitem__(self, i: int) -> pb.DesignEvaluation:
        return self._fetch()[i]

    def to_list(self) -> List[pb.DesignEvaluation]:
        """Every evaluation of the listing, in its order."""
        return list(self._fetch())

    def to_pandas(self) -> "pandas.DataFrame":
        """One row per evaluation, in listing order, the columns EVALUATION_COLUMNS
        (docs/reference/tables.md): the 8 design variables, status, objective,
        l_per_100km, fuel_g, mass, cost, TCO, the scaled constraints,
        violations, phase, iteration, grid_error_g, key, cache_hit. A missing
        number is NaN, a missing text "" (as the CSV tables' empty cells). A
        study's listing fetches the study (GetStudy) for its objective and
        each row's point: phase, iteration, scaled constraints.
        """
        import pandas as pd

        items = self._fetch()
        points, objective = {}, pb.STUDY_OBJECTIVE_UNSPECIFIED
        if self._request.study_id:
            study = self._client.get(self._request.study_id)
            objective = study.spec.objective
            for p in study.result.evaluations:
                points.setdefault(_design_key(p.design), p)
        rows = [evaluation_row(e, points.get(_design_key(e.design)), objective) for e in items]
        return pd.DataFrame.from_records(rows, columns=list(EVALUATION_COLUMNS))


class Lookup:
    """A LookupDesigns answer: found[i] and evaluations[i] for designs[i].

    to_pandas() is a DataFrame with one row per design, the columns
    EVALUATION_COLUMNS, then "found" (the server sets the mass and cost for
    every design; a missing design has NaN fuel and TCO).
    """

    def __init__(self, found: Sequence[bool], evaluations: Sequence[pb.DesignEvaluation]) -> None:
        self.found = list(found)
        self.evaluations = list(evaluations)

    def __len__(self) -> int:
        return len(self.evaluations)

    def to_pandas(self) -> "pandas.DataFrame":
        import pandas as pd

        rows = []
        for f, e in zip(self.found, self.evaluations):
            row = evaluation_row(e)
            row["found"] = bool(f)
            rows.append(row)
        columns = list(EVALUATION_COLUMNS) + ["found"]
        return pd.DataFrame.from_records(rows, columns=columns)


def _design_key(d):
    return tuple(getattr(d, v) for v in DESIGN_VARIABLES)


def _number(v):
    return math.inf if v >= 1e299 else -math.inf if v <= -1e299 else v


def evaluation_row(e: pb.DesignEvaluation, point: Optional[pb.StudyPoint] = None,
                   objective: int = pb.STUDY_OBJECTIVE_UNSPECIFIED) -> Dict[str, Any]:
    """A DesignEvaluation as a dict over EVALUATION_COLUMNS, as
    api::EvaluationTableCells: `point` (a StudyPoint) gives phase, iteration,
    the scaled constraints, violations and cache_hit; `objective` (the study's
    StudyObjective) picks the objective column (tco_usd for TCO, else
    l_per_100km). NaN / "" where the message carries no value."""
    optimal = e.status == pb.EVALUATION_STATUS_OPTIMAL
    cost = e.HasField("cost")
    mass = e.HasField("component_mass") or e.vehicle_mass_kg != 0
    nan = float("nan")
    row = {v: getattr(e.design, v) for v in DESIGN_VARIABLES}
    row["status"] = pb.EvaluationStatus.Name(e.status)
    if objective == pb.STUDY_OBJECTIVE_TCO:
        row["objective"] = e.tco_usd if optimal and cost else nan
    else:
        row["objective"] = e.l_per_100km if optimal else nan
    row.update(l_per_100km=e.l_per_100km if optimal else nan, fuel_g=e.fuel_g if optimal else nan)
    row["vehicle_mass_kg"] = e.vehicle_mass_kg if mass else nan
    for f in MASS_COLUMNS[1:]:
        row[f] = getattr(e.component_mass, f) if mass else nan
    for f in ("battery_usd", "motor_usd", "engine_usd", "retail_usd"):
        row[f] = getattr(e.cost, f) if cost else nan
    row["tco_usd"] = e.tco_usd if optimal and cost else nan
    row["fuel_cost_usd"] = e.fuel_cost_usd if optimal and cost else nan
    wear = optimal and e.HasField("wear")
    life = wear and e.wear.battery_life_km > 0
    replaced = wear and e.HasField("replacement")
    row["battery_life_km"] = e.wear.battery_life_km if life else nan
    row["battery_life_years"] = e.replacement.life_years if replaced else nan
    for f in ("battery_damage_per_100km", "peak_c_rate", "rms_c_rate"):
        row[f] = getattr(e.wear, f) if wear else nan
    cycles = sum(c.equivalent_full_cycles for c in e.cycles)
    damage = sum(c.battery_damage for c in e.cycles)
    row["equivalent_full_cycles"] = cycles / damage if life and damage > 0 else nan
    row["battery_replacements"] = e.replacement.replacements if replaced else nan
    row["replacement_net_usd"] = e.replacement.net_usd if replaced else nan
    for i, f in enumerate(CONSTRAINT_COLUMNS):
        row[f] = _number(point.scaled_constraints[i]) if point is not None and i < len(point.scaled_constraints) else nan
    row["violations"] = point.violations if point is not None else e.violations
    row["phase"] = pb.StudyPhase.Name(point.phase) if point is not None else ""
    row["iteration"] = point.iteration if point is not None else nan
    row["grid_error_g"] = e.grid_error_estimate_g if optimal else nan
    row["key"] = e.key
    row["cache_hit"] = point.cache_hit if point is not None else e.cache_hit
    return row


def trajectory_to_pandas(evaluation: pb.DesignEvaluation) -> "pandas.DataFrame":
    """The trajectory of a DesignEvaluation (evaluate(include_trajectory=True))
    as a DataFrame with the columns TRAJECTORY_COLUMNS, one row per stage (the
    table `hevsize evaluate --trajectory` writes)."""
    import pandas as pd

    rows = []
    for k, t in enumerate(evaluation.trajectory):
        row = {"stage": k}
        for f in TRAJECTORY_COLUMNS[1:]:
            row[f] = getattr(t, f)
        rows.append(row)
    return pd.DataFrame.from_records(rows, columns=list(TRAJECTORY_COLUMNS))
