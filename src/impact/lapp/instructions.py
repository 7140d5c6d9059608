"""The instructions of the LAPP baseline: which objects the robot may touch, in words.

LAPP (Xie et al., "Language-Conditioned Path Planning") conditions its collision function on
an instruction such as "You can collide with the pitcher and the sugar box." The data set
(`impact.lapp.data`) writes each allowed set with a template the generator picks, so the
model sees paraphrases; at plan time `paper_instruction` states the paper's low-cost set
with the first template. Objects are named by their labels; the target is never named (it is
always allowed).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

# "{objects}" is replaced by the allowed labels, each with "the": "the a, the b and the c".
ALLOWED_TEMPLATES = (
    "You can collide with {objects}.",
    "It is fine to touch {objects}.",
    "Contact with {objects} is acceptable; avoid everything else.",
    "Only {objects} may be bumped.",
    "You are allowed to push {objects}, but nothing else.",
    "Avoid every object except {objects}.",
    "Touching {objects} is okay; keep clear of the rest.",
)
# The instructions that allow no object (the target aside).
NOTHING_TEMPLATES = (
    "You may not touch anything.",
    "Do not collide with any object.",
    "Avoid contact with everything on the table.",
    "Touch nothing on the way.",
    "No object may be bumped.",
    "Keep clear of all the objects.",
)
TEMPLATES = (*ALLOWED_TEMPLATES, *NOTHING_TEMPLATES)  # as meta.json lists them


def join_labels(labels: Sequence[str]) -> str:
    """ "the a", "the a and the b", "the a, the b and the c": each distinct label once, in
    the order given. ValueError for no labels or an empty one."""
    distinct = list(dict.fromkeys(label.strip() for label in labels))
    if not distinct or any(not label for label in distinct):
        raise ValueError(f"join_labels needs non-empty labels, got {list(labels)!r}")
    named = [f"the {label}" for label in distinct]
    if len(named) == 1:
        return named[0]
    return ", ".join(named[:-1]) + " and " + named[-1]


def _fill(template: str, labels: Sequence[str]) -> str:
    return template.format(objects=join_labels(labels)) if labels else template


def instruction_for(labels: Sequence[str], rng: np.random.Generator) -> str:
    """An instruction allowing the objects with these labels (the target's excluded), in a
    template `rng` picks; no labels give a "touch nothing" paraphrase. Labels that repeat
    (two wine glasses) are named once."""
    templates = ALLOWED_TEMPLATES if labels else NOTHING_TEMPLATES
    return _fill(templates[int(rng.integers(len(templates)))], labels)


def paper_instruction(labels: Sequence[str]) -> str:
    """The plan-time instruction for these allowed labels: always the first template
    ("You can collide with the a and the b." or "You may not touch anything.")."""
    return _fill(ALLOWED_TEMPLATES[0] if labels else NOTHING_TEMPLATES[0], labels)
