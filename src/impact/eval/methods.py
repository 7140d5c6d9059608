"""The methods registry: the rows of the paper's Table I and its ablation, by id."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum

from impact.errors import InputError
from impact.planning.astar import AStarOptions, ContactAwareAStar
from impact.planning.protocol import Planner
from impact.planning.sampling import SamplingOptions, SamplingPlanner
from impact.planning.types import MapKind


class CostSource(StrEnum):
    """Where a method's object costs come from."""

    PROVIDER = "provider"  # the trial's cost provider (a VLM, offline, manual, replay)
    NONE = "none"  # no costs: every non-target object is an obstacle
    ZERO = "zero"  # ablation: every object costs 0, every collision allowed
    # LAPP: no VLM; a person's instruction, written from the scene file's reference costs
    INSTRUCTION = "instruction"


@dataclass(frozen=True)
class Method:
    """One row of the table: where costs come from and which planner plans."""

    id: str
    costs: CostSource
    make_planner: Callable[[], Planner]
    description: str
    replan: bool = False  # closed loop: re-observe and re-plan after every push
    # rehearse the plan among the perceived shapes first (`sim.rehearsal`); re-plan around
    # the objects it moved off their prediction
    rehearse: bool = False
    # what a bench worker loads once, before its first trial of this method, so that every
    # trial it forks inherits it instead of loading it again (LAPP's sentence encoder, ~1 s)
    warm: Callable[[], None] | None = None


def _astar(name: str, **kw) -> Callable[[], Planner]:
    return lambda: ContactAwareAStar(AStarOptions(name, **kw))


def _sampling(name: str, algorithm: str, **kw) -> Callable[[], Planner]:
    return lambda: SamplingPlanner(SamplingOptions(name, algorithm, **kw))


def _lapp() -> Planner:
    """LAPP with the model it will use named in its options (the bench records them)."""
    from impact.lapp.planner import LappOptions, LappPlanner, model_digest, model_path

    try:
        path = model_path()
    except InputError:  # planning then stops with the line that says how to train one
        return LappPlanner()
    return LappPlanner(LappOptions(model=str(path), model_sha256=model_digest(path)))


def _warm_lapp() -> None:
    from impact.lapp.compiled import warm
    from impact.lapp.text import SentenceEncoder

    SentenceEncoder.load()
    warm()


_NODIR = {"map_kind": MapKind.M, "directional": False}
_CF = {"allow_push": False, "collision_free": True}

METHODS: dict[str, Method] = {
    m.id: m
    for m in (
        Method("impact", CostSource.PROVIDER, _astar("impact"), "contact-aware A* on M'"),
        Method(
            "impact_replan",
            CostSource.PROVIDER,
            _astar("impact_replan"),
            "IMPACT in closed loop: after each push, observe again and re-plan (not in the paper)",
            replan=True,
        ),
        Method(
            "impact_descend",
            CostSource.PROVIDER,
            _astar("impact_descend", descend_anywhere=True),
            "IMPACT that may fly above everything and descend at any free point (not in the paper)",
        ),
        Method(
            "impact_rehearse",
            CostSource.PROVIDER,
            _astar("impact_rehearse"),
            "IMPACT whose plan is first rehearsed in PyBullet among the perceived shapes and "
            "re-planned around objects it moved off their prediction (not in the paper)",
            rehearse=True,
        ),
        Method(
            "astar_nodir",
            CostSource.PROVIDER,
            _astar("astar_nodir", **_NODIR),
            "the same A* on M (no directional push safety)",
        ),
        Method(
            "astar_nodir_descend",
            CostSource.PROVIDER,
            _astar("astar_nodir_descend", **_NODIR, descend_anywhere=True),
            "the A* without direction that may fly above everything and descend at any free "
            "point: `impact_descend`'s ablation (not in the paper)",
        ),
        Method("rrt", CostSource.PROVIDER, _sampling("rrt", "rrt"), "OMPL RRT over V"),
        Method("rrtstar", CostSource.PROVIDER, _sampling("rrtstar", "rrtstar"), "OMPL RRT* over V"),
        Method("cf_astar", CostSource.NONE, _astar("cf_astar", **_CF), "collision-free A* on M'"),
        Method(
            "cf_astar_nodir",
            CostSource.NONE,
            _astar("cf_astar_nodir", **_CF, **_NODIR),
            "collision-free A* on M",
        ),
        Method(
            "cf_rrt",
            CostSource.NONE,
            _sampling("cf_rrt", "rrt", collision_free=True),
            "collision-free OMPL RRT",
        ),
        Method(
            "cf_rrtstar",
            CostSource.NONE,
            _sampling("cf_rrtstar", "rrtstar", collision_free=True),
            "collision-free OMPL RRT*",
        ),
        Method(
            "lapp",
            CostSource.INSTRUCTION,
            _lapp,
            "LAPP: OMPL RRT whose validity check is a learned language-conditioned collision "
            "function (impact[lapp])",
            warm=_warm_lapp,
        ),
        Method(
            "impact_samecost",
            CostSource.ZERO,
            _astar("impact_samecost"),
            "ablation: contact-aware A* with every object cost 0",
        ),
        Method(
            "rrt_samecost",
            CostSource.ZERO,
            _sampling("rrt_samecost", "rrt"),
            "ablation: RRT with every object cost 0",
        ),
        Method(
            "rrtstar_samecost",
            CostSource.ZERO,
            _sampling("rrtstar_samecost", "rrtstar"),
            "ablation: RRT* with every object cost 0",
        ),
    )
}

# The paper's pairs (Sec. V-E, the user study): each method with provider costs beside the
# collision-free planner of its kind, the same search without contact.
COLLISION_FREE_COUNTERPART: dict[str, str] = {
    "impact": "cf_astar",
    "impact_replan": "cf_astar",
    "impact_descend": "cf_astar",
    "astar_nodir": "cf_astar_nodir",
    "astar_nodir_descend": "cf_astar_nodir",
    "rrt": "cf_rrt",
    "rrtstar": "cf_rrtstar",
}

GROUPS: dict[str, tuple[str, ...]] = {
    "paper": (
        "cf_rrt",
        "cf_rrtstar",
        "cf_astar_nodir",
        "cf_astar",
        "rrt",
        "rrtstar",
        "astar_nodir",
        "impact",
        "lapp",
    ),
    "ablation": ("rrt_samecost", "rrtstar_samecost", "impact_samecost"),
}
GROUPS["all"] = (
    *GROUPS["paper"],
    *GROUPS["ablation"],
    "impact_replan",
    "impact_descend",
    "astar_nodir_descend",
    "impact_rehearse",
)


def check_registry() -> None:
    """Every method pairs its cost source with a planner that can use it."""
    for m in METHODS.values():
        planner = m.make_planner()
        if planner.name != m.id:
            raise AssertionError(f"method {m.id}: its planner is called {planner.name}")
        if (m.costs is CostSource.NONE) == planner.allows_contact:
            raise AssertionError(
                f"method {m.id}: cost source {m.costs} does not fit a planner that "
                f"{'allows' if planner.allows_contact else 'forbids'} contact"
            )
        if m.rehearse and not isinstance(planner, ContactAwareAStar):
            raise AssertionError(f"method {m.id}: only the A* family re-plans around objects")
    for method, counterpart in COLLISION_FREE_COUNTERPART.items():
        if METHODS[method].costs is not CostSource.PROVIDER:
            raise AssertionError(f"pair {method}: it takes no provider costs")
        if METHODS[counterpart].costs is not CostSource.NONE:
            raise AssertionError(f"pair {method}: {counterpart} is not collision-free")


# Methods a group names only where they can run (LAPP needs its optional extra and a model).
NEEDS_EXTRA = frozenset({"lapp"})


def _other_rig(cameras: tuple | None) -> str:
    """Why LAPP cannot run with these cameras, or "": its model reads each camera's picture
    where the default rig's calibrations project (`impact.lapp.glimpse`), and `impact lapp
    data` renders with that rig."""
    from impact.sim.config import SimConfig

    if cameras is None or tuple(cameras) == tuple(SimConfig().cameras):
        return ""
    return (
        "lapp: its model is trained on the simulator's default cameras, and the config "
        "changes sim.cameras"
    )


def resolve_methods(
    spec: str, option: str = "--methods", cameras: tuple | None = None
) -> tuple[str, ...]:
    """Comma-separated method ids or group names -> method ids, in order, without repeats.
    A group leaves out LAPP where it cannot run; naming `lapp` there is an InputError that
    says what is missing. `cameras`: the trials' camera rig (`SimConfig.cameras` of the
    resolved config); LAPP cannot run on another rig than the default its model saw."""
    out: list[str] = []
    for part in (p.strip() for p in spec.split(",")):
        if not part:
            continue
        ids = GROUPS.get(part, (part,))
        for i in ids:
            if i not in METHODS:
                known = ", ".join([*GROUPS, *METHODS])
                raise InputError(f"{option}: unknown method or group '{i}' (known: {known})")
            if i in NEEDS_EXTRA:
                from impact.lapp.planner import unavailable

                why = unavailable() or _other_rig(cameras)
                if why and part in GROUPS:
                    continue
                if why:
                    raise InputError(f"{option}: {why}")
            if i not in out:
                out.append(i)
    if not out:
        raise InputError(f"{option}: no method given")
    return tuple(out)
