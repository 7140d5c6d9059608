"""Claude models through the official `anthropic` SDK (Messages API, base64 image block)."""

from __future__ import annotations

import base64

import numpy as np

from impact.semantics.chat import ChatProvider, Reply, Turn, keyed_sdk, shown, token_count
from impact.semantics.config import CostConfig
from impact.semantics.deadline import obey_deadlines
from impact.semantics.errors import ProtocolError
from impact.semantics.model import CostRequest

DEFAULT_MODEL = "claude-sonnet-4-5"
KEY_ENV = "ANTHROPIC_API_KEY"


def _text(response: object) -> str:
    """The text blocks of a message, joined; ProtocolError when the body is not a message."""
    content = getattr(response, "content", None)
    if not isinstance(content, list):
        raise ProtocolError(shown(response))
    texts = [getattr(block, "text", None) for block in content]
    kinds = [getattr(block, "type", None) for block in content]
    if any(k == "text" and not isinstance(t, str) for k, t in zip(kinds, texts, strict=True)):
        raise ProtocolError("a message with a text block that holds no text")
    return "".join(t for k, t in zip(kinds, texts, strict=True) if k == "text")


class AnthropicProvider(ChatProvider):
    """Messages with the image first, then the prompt; the JSON shape is asked in the text."""

    kind = "anthropic"
    protocol = "the Anthropic Messages API"

    def __init__(
        self, model: str, config: CostConfig, rng: np.random.Generator | None = None
    ) -> None:
        model = model or DEFAULT_MODEL
        sdk, key, key_env = keyed_sdk("anthropic", model, config, KEY_ENV)
        super().__init__(model, config, secrets=(key,), rng=rng)
        self._key_env = key_env
        self._sdk = sdk
        http_client = sdk.DefaultHttpxClient()  # the SDK's defaults, env proxies included
        obey_deadlines(http_client)
        self._client = sdk.Anthropic(
            api_key=key,
            base_url=config.base_url,
            timeout=config.timeout_s,
            max_retries=0,
            http_client=http_client,
        )

    def _messages(self, turns: list[Turn], request: CostRequest) -> list[dict]:
        messages = []
        for turn in turns:
            content: list[dict] = []
            if turn.image:
                content.append(
                    {
                        "type": "image",
                        "source": {
                            "type": "base64",
                            "media_type": request.media_type,
                            "data": base64.b64encode(request.image).decode("ascii"),
                        },
                    }
                )
            content.append({"type": "text", "text": turn.text})
            messages.append({"role": turn.role, "content": content})
        return messages

    def _send(self, turns: list[Turn], request: CostRequest) -> Reply:
        options: dict = {}
        if self.config.temperature is not None:
            options["temperature"] = min(self.config.temperature, 1.0)  # Anthropic: 0..1
        response = self._client.messages.create(
            model=self.model,
            max_tokens=self.config.max_output_tokens,
            messages=self._messages(turns, request),
            **options,
        )
        usage = getattr(response, "usage", None)
        return Reply(
            _text(response),
            input_tokens=token_count(usage, "input_tokens"),
            output_tokens=token_count(usage, "output_tokens"),
        )

    def _is_timeout(self, exc: BaseException) -> bool:
        return isinstance(exc, self._sdk.APITimeoutError)

    def _is_connection_error(self, exc: BaseException) -> bool:
        return isinstance(exc, self._sdk.APIConnectionError)

    def _status(self, exc: BaseException) -> tuple[int, dict[str, str]] | None:
        if isinstance(exc, self._sdk.APIStatusError):
            return exc.status_code, dict(exc.response.headers)
        return None
