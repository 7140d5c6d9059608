"""The one settings model of the cost stage (Sec. IV-A): network, retries, sampling, cache."""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator


def default_cache_dir() -> Path:
    """$IMPACT_CACHE_DIR/vlm if set, else ~/.cache/impact/vlm."""
    from impact.outputs import cache_folder

    return cache_folder("vlm")


class CostConfig(BaseModel):
    """How object costs are asked for. Times in seconds; every field validated on construction."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    timeout_s: float = Field(default=60.0, gt=0)  # total per HTTP attempt, connect to last byte
    max_attempts: int = Field(default=5, ge=1)  # HTTP attempts per request, the first included
    backoff_initial_s: float = Field(default=1.0, ge=0)  # first retry wait (doubles each time)
    backoff_max_s: float = Field(default=30.0, ge=0)  # ceiling of the exponential wait
    backoff_jitter_s: float = Field(default=1.0, ge=0)  # uniform random extra per wait, 0..this
    max_retry_after_s: float = Field(default=120.0, ge=0)  # longest Retry-After honoured
    retry_timeouts: bool = False  # a timed-out request may be billed: not retried by default
    temperature: float | None = Field(default=None, ge=0, le=2)  # None: the provider's default
    max_output_tokens: int = Field(default=1024, ge=16)  # Anthropic needs it; Ollama num_predict
    json_mode: bool = True  # ask OpenAI-compatible servers / Ollama for a JSON response format
    samples: int = Field(default=1, ge=1, le=50)  # K answers, per-object median (paper: 1)
    fallback: Literal["none", "offline"] = "none"  # on CostError: fail, or offline costs
    base_url: str | None = None  # OpenAI-compatible server, Anthropic endpoint or Ollama host
    api_key_env: str | None = None  # variable holding the key; None: the provider's default
    use_cache: bool = True
    cache_dir: Path | None = None  # None: default_cache_dir()

    @model_validator(mode="after")
    def _backoff_ordered(self) -> CostConfig:
        if self.backoff_max_s < self.backoff_initial_s:
            raise ValueError("backoff_max_s must be >= backoff_initial_s")
        return self

    @property
    def cache_root(self) -> Path:
        return self.cache_dir if self.cache_dir is not None else default_cache_dir()
