"""Words for scene descriptions: asset labels, lists of them, what stands on what."""

from __future__ import annotations

from collections.abc import Sequence

from impact.scene.assets import get_asset
from impact.scene.generate.pieces import Piece


def stack_text(pieces: Sequence[Piece]) -> str:
    """'; a mug stands on the stack of books' for each stacked piece, else ''."""
    return "".join(
        f"; a {label(p.asset)} stands on the {label(pieces[p.on].asset)}"
        for p in pieces
        if p.on is not None
    )


def label(asset: str) -> str:
    return get_asset(asset).label


def listing(assets: Sequence[str]) -> str:
    labels = [label(a) for a in assets]
    return labels[0] if len(labels) == 1 else ", ".join(labels[:-1]) + " and " + labels[-1]
