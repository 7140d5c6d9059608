"""Local models through the `ollama` client (host: `--base-url`, else $OLLAMA_HOST)."""

from __future__ import annotations

import os

import numpy as np

from impact.semantics.chat import ChatProvider, Reply, Turn, import_sdk, token_count
from impact.semantics.config import CostConfig
from impact.semantics.deadline import obey_deadlines
from impact.semantics.model import CostRequest

DEFAULT_MODEL = "llava"


class OllamaProvider(ChatProvider):
    """/api/chat with the image attached to the first user turn and `format: json`."""

    kind = "ollama"
    protocol = "the Ollama API"

    def __init__(
        self, model: str, config: CostConfig, rng: np.random.Generator | None = None
    ) -> None:
        model = model or DEFAULT_MODEL
        sdk = import_sdk("ollama", f"ollama:{model}")
        self._httpx = import_sdk("httpx", f"ollama:{model}")
        secret = os.environ.get("OLLAMA_API_KEY", "")  # the client sends it when set
        super().__init__(model, config, secrets=(secret,) if secret else (), rng=rng)
        self._sdk = sdk
        self._client = sdk.Client(host=config.base_url, timeout=config.timeout_s)
        # its httpx.Client: the ollama client takes none from outside, and a `transport=`
        # would drop the proxies from the environment
        obey_deadlines(self._client._client)

    def _send(self, turns: list[Turn], request: CostRequest) -> Reply:
        messages = []
        for turn in turns:
            message: dict = {"role": turn.role, "content": turn.text}
            if turn.image:
                message["images"] = [request.image]
            messages.append(message)
        options: dict = {"num_predict": self.config.max_output_tokens}
        if self.config.temperature is not None:
            options["temperature"] = self.config.temperature
        response = self._client.chat(
            model=self.model,
            messages=messages,
            format="json" if self.config.json_mode else None,
            options=options,
        )
        return Reply(  # the client validated the body against its ChatResponse model
            response.message.content or "",
            input_tokens=token_count(response, "prompt_eval_count"),
            output_tokens=token_count(response, "eval_count"),
        )

    def _is_timeout(self, exc: BaseException) -> bool:
        return isinstance(exc, self._httpx.TimeoutException)

    def _is_connection_error(self, exc: BaseException) -> bool:
        # the client turns httpx.ConnectError into the builtin ConnectionError
        return isinstance(exc, ConnectionError | self._httpx.TransportError)

    def _status(self, exc: BaseException) -> tuple[int, dict[str, str]] | None:
        if isinstance(exc, self._sdk.ResponseError) and exc.status_code > 0:
            return exc.status_code, {}
        return None
