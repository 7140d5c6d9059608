"""Fixtures of the cost-stage tests: the commands on a test app, the fake VLM server, fake
keys, a small request."""

from __future__ import annotations

import pytest
import typer
from fake_vlm import FAKE_ANTHROPIC_KEY, FAKE_OPENAI_KEY, FakeVLMServer, png_bytes

from impact.semantics.commands import register
from impact.semantics.model import CostRequest, RatedObject


@pytest.fixture(scope="session")
def app() -> typer.Typer:
    """`impact costs` and `impact export-replay` registered on a fresh app."""
    app = typer.Typer(pretty_exceptions_enable=False)

    @app.callback()
    def main() -> None:
        """impact (test app)."""

    register(app)
    return app


@pytest.fixture()
def vlm_server():
    server = FakeVLMServer()
    yield server
    server.close()


@pytest.fixture()
def fake_keys(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("OPENAI_API_KEY", FAKE_OPENAI_KEY)
    monkeypatch.setenv("ANTHROPIC_API_KEY", FAKE_ANTHROPIC_KEY)
    monkeypatch.delenv("OPENAI_BASE_URL", raising=False)
    monkeypatch.delenv("ANTHROPIC_BASE_URL", raising=False)
    monkeypatch.delenv("OLLAMA_API_KEY", raising=False)


@pytest.fixture()
def request3() -> CostRequest:
    """Three numbered objects and a tiny PNG: what a provider is asked."""
    objects = (
        RatedObject(1, "wine_glass", "wine glass"),
        RatedObject(2, "box", "cardboard box"),
        RatedObject(3, "foam", "foam block"),
    )
    prompt = "Rate these:\n(1) wine glass\n(2) cardboard box\n(3) foam block\nAnswer in JSON."
    return CostRequest(prompt=prompt, image=png_bytes(), media_type="image/png", objects=objects)
