"""Rating one scene view: the marked front image and object list in, costs by name out.

The target is not rated: it is left out of the numbered list (and is not marked in the
image), since the paper fixes its cost at -1 whatever a model would say, and it always
gets -1 here. The prompt stays task-agnostic, as in the paper.
"""

from __future__ import annotations

import io
import logging
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
from PIL import Image

from impact.perception.marks import MarkedImage, mark_objects
from impact.scene.assets import get_asset
from impact.scene.observation import Observation
from impact.scene.spec import SceneSpec
from impact.semantics.config import CostConfig
from impact.semantics.errors import CostError
from impact.semantics.layout import observed_layout
from impact.semantics.model import (
    TARGET_COST,
    CostAnswer,
    CostProvider,
    CostRequest,
    ObjectCosts,
    RatedObject,
)
from impact.semantics.prompt import DEFAULT_TEMPLATE, render_prompt

logger = logging.getLogger(__name__)

_MAGIC = (
    (b"\x89PNG\r\n\x1a\n", "image/png"),
    (b"\xff\xd8\xff", "image/jpeg"),
    (b"GIF87a", "image/gif"),
    (b"GIF89a", "image/gif"),
)


def media_type_of(data: bytes) -> str:
    """The real type of encoded image bytes, from their signature."""
    for magic, kind in _MAGIC:
        if data.startswith(magic):
            return kind
    if data[:4] == b"RIFF" and data[8:12] == b"WEBP":
        return "image/webp"
    raise ValueError("not a PNG, JPEG, GIF or WebP image")


def encode_png(image: np.ndarray) -> bytes:
    """(H, W, 3) uint8 -> PNG bytes (lossless, so the marks stay sharp)."""
    buffer = io.BytesIO()
    Image.fromarray(image).save(buffer, format="PNG", optimize=False)
    return buffer.getvalue()


def scene_labels(spec: SceneSpec) -> dict[str, str]:
    """What the VLM is told each object is: the scene's label, else the asset's default."""
    return {o.name: spec.label_of(o.name, get_asset(o.asset).label) for o in spec.objects}


def build_request(
    spec: SceneSpec, observation: Observation, template: str = DEFAULT_TEMPLATE
) -> tuple[CostRequest, MarkedImage]:
    """The request for sample 0 and the marked image it shows (every object but the target)."""
    names = [o.name for o in spec.objects if o.name != spec.target]
    return build_request_for(names, scene_labels(spec), observation, template)


def build_request_for(
    names: Sequence[str],
    labels: Mapping[str, str],
    observation: Observation,
    template: str = DEFAULT_TEMPLATE,
) -> tuple[CostRequest, MarkedImage]:
    """`build_request` for objects given by name and label (a capture folder has no scene
    file): `names` are the objects to rate, the target left out."""
    marked = mark_objects(observation.front, names, labels)
    image = encode_png(marked.image)
    objects = tuple(RatedObject(m.number, m.name, m.label) for m in marked.marks)
    gaps, supports = observed_layout(observation, {m.name: m.number for m in marked.marks})
    request = CostRequest(
        prompt=render_prompt(template, marked.object_list()),
        image=image,
        media_type=media_type_of(image),
        objects=objects,
        gaps=gaps,
        supports=supports,
    )
    return request, marked


def median_cost(values: Sequence[int]) -> int:
    """The per-object median over samples, halves rounded up (toward caution)."""
    return math.floor(float(np.median(values)) + 0.5)


def _unique(items: Sequence[str]) -> tuple[str, ...]:
    return tuple(dict.fromkeys(items))


@dataclass(frozen=True)
class RatedRequest:
    """K answers to one request and their per-object medians (costs by mark number).

    provider: who produced the costs (names the fallback when it was used). spread: max - min
    over the samples.
    """

    provider: str
    answers: tuple[CostAnswer, ...]
    costs: dict[int, int]
    spread: dict[int, int]
    warnings: tuple[str, ...]


def rate_request(
    request: CostRequest,
    provider: CostProvider,
    config: CostConfig,
    fallback: CostProvider | None = None,
) -> RatedRequest:
    """Ask `config.samples` times (sample 0..K-1); with a fallback, a CostError switches to it."""
    answers: list[CostAnswer] = []
    label = provider.name
    try:
        for k in range(config.samples):
            answers.append(provider.rate(replace(request, sample=k)))
    except CostError as exc:
        if fallback is None:
            raise
        logger.warning("%s; using %s costs", exc, fallback.name)
        label = f"{fallback.name} (fallback from {provider.name})"
        note = f"{exc}; using the {fallback.name} costs instead (--fallback {fallback.name})"
        answers = [fallback.rate(replace(request, sample=k)) for k in range(config.samples)]
        answers[0] = replace(answers[0], warnings=(note, *answers[0].warnings))
    numbers = request.numbers
    return RatedRequest(
        provider=label,
        answers=tuple(answers),
        costs={n: median_cost([a.costs[n] for a in answers]) for n in numbers},
        spread={
            n: max(a.costs[n] for a in answers) - min(a.costs[n] for a in answers) for n in numbers
        },
        warnings=_unique([w for a in answers for w in a.warnings]),
    )


def rate_scene(
    spec: SceneSpec,
    observation: Observation,
    provider: CostProvider,
    config: CostConfig | None = None,
    template: str = DEFAULT_TEMPLATE,
) -> ObjectCosts:
    """Object costs for one scene view (Sec. IV-A), by object name, target -1."""
    return rate_objects(
        spec.name,
        scene_labels(spec),
        spec.target,
        observation,
        provider,
        config,
        template,
        reference={o.name: o.reference_cost for o in spec.objects},
    )


def rate_objects(
    scene: str,
    labels: Mapping[str, str],
    target: str,
    observation: Observation,
    provider: CostProvider,
    config: CostConfig | None = None,
    template: str = DEFAULT_TEMPLATE,
    reference: Mapping[str, int] | None = None,
) -> ObjectCosts:
    """`rate_scene` for objects given as name -> label (in scene order, target included), as
    a capture folder gives them; `reference` is empty when there is no human judgement."""
    config = config or CostConfig()
    fallback = None
    if config.fallback == "offline":
        from impact.semantics.offline import OfflineProvider

        fallback = OfflineProvider()
    names = [n for n in labels if n != target]
    request, marked = build_request_for(names, labels, observation, template)
    rated = rate_request(request, provider, config, fallback)
    warnings = rated.warnings
    by_name = {marked.name_of(n): c for n, c in rated.costs.items()}
    by_name[target] = TARGET_COST
    ordered = {n: by_name[n] for n in labels}
    spread_by_name = {marked.name_of(n): s for n, s in rated.spread.items()}
    if config.samples > 1:
        wide = [f"{n} {s}" for n, s in spread_by_name.items() if s > 0]
        if wide:
            warnings = (*warnings, f"samples disagree (max - min): {', '.join(wide)}")
    return ObjectCosts(
        scene=scene,
        provider=rated.provider,
        target=target,
        costs=ordered,
        reference=dict(reference or {}),
        warnings=warnings,
        samples=config.samples,
        spread=spread_by_name,
        answers=rated.answers,
        numbers={m.name: m.number for m in marked.marks},
    )
