"""GPT-4o (the paper's VLM) or any OpenAI-compatible server (vLLM, LM Studio, Gemini's
compatible endpoint) through the official `openai` SDK."""

from __future__ import annotations

import base64

import numpy as np

from impact.semantics.chat import ChatProvider, Reply, Turn, keyed_sdk, shown, token_count
from impact.semantics.config import CostConfig
from impact.semantics.deadline import obey_deadlines
from impact.semantics.errors import ProtocolError
from impact.semantics.model import CostRequest

DEFAULT_MODEL = "gpt-4o"
KEY_ENV = "OPENAI_API_KEY"


def data_uri(image: bytes, media_type: str) -> str:
    return f"data:{media_type};base64,{base64.b64encode(image).decode('ascii')}"


def _content(response: object) -> str:
    """The first choice's text ('' when the model sent none); ProtocolError when the body is
    not a chat completion (an HTML page, `{}`, a choice without a message)."""
    choices = getattr(response, "choices", None)
    if not isinstance(choices, list) or not choices:
        raise ProtocolError(shown(response))
    message = getattr(choices[0], "message", None)
    content = getattr(message, "content", None)
    if message is None or not isinstance(content, str | None):
        raise ProtocolError("a chat completion whose first choice has no text message")
    return content or ""


class OpenAIProvider(ChatProvider):
    """Chat completions with the image as a data URI and a JSON response format."""

    kind = "openai"
    protocol = "an OpenAI-compatible API"

    def __init__(
        self, model: str, config: CostConfig, rng: np.random.Generator | None = None
    ) -> None:
        model = model or DEFAULT_MODEL
        sdk, key, key_env = keyed_sdk("openai", model, config, KEY_ENV)
        super().__init__(model, config, secrets=(key,), rng=rng)
        self._key_env = key_env
        self._sdk = sdk
        http_client = sdk.DefaultHttpxClient()  # the SDK's defaults, env proxies included
        obey_deadlines(http_client)
        self._client = sdk.OpenAI(
            api_key=key,
            base_url=config.base_url,
            timeout=config.timeout_s,
            max_retries=0,
            http_client=http_client,
        )

    def _messages(self, turns: list[Turn], request: CostRequest) -> list[dict]:
        messages = []
        for turn in turns:
            if turn.image:
                content: object = [
                    {"type": "text", "text": turn.text},
                    {
                        "type": "image_url",
                        "image_url": {"url": data_uri(request.image, request.media_type)},
                    },
                ]
            else:
                content = turn.text
            messages.append({"role": turn.role, "content": content})
        return messages

    def _send(self, turns: list[Turn], request: CostRequest) -> Reply:
        options: dict = {}
        if self.config.json_mode:
            options["response_format"] = {"type": "json_object"}
        if self.config.temperature is not None:
            options["temperature"] = self.config.temperature
        response = self._client.chat.completions.create(
            model=self.model, messages=self._messages(turns, request), **options
        )
        return Reply(
            _content(response),
            input_tokens=token_count(getattr(response, "usage", None), "prompt_tokens"),
            output_tokens=token_count(getattr(response, "usage", None), "completion_tokens"),
        )

    def _is_timeout(self, exc: BaseException) -> bool:
        return isinstance(exc, self._sdk.APITimeoutError)

    def _is_connection_error(self, exc: BaseException) -> bool:
        return isinstance(exc, self._sdk.APIConnectionError)

    def _status(self, exc: BaseException) -> tuple[int, dict[str, str]] | None:
        if isinstance(exc, self._sdk.APIStatusError):
            return exc.status_code, dict(exc.response.headers)
        return None
