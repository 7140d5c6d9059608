"""Which stored trials one report covers: one cost provider, one config, the newest row of
each (scene, method, seed). Rows of other providers or configs stay in the database; a
table never mixes them (`impact report --costs ... --config ...` picks another)."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from impact.errors import InputError, literal
from impact.eval.store import ResultStore, StoredTrial
from impact.eval.trial_config import UNRECORDED, config_id, describe_config


def choose_costs(store: ResultStore, trials: Sequence[StoredTrial], costs: str | None) -> str:
    """The cost provider to report: given, else the latest bench run's, else the only one."""
    if costs is not None:
        present = sorted({t.key.costs for t in trials} - {""})
        if trials and costs not in present:  # (no trials at all: "no finished trials" says so)
            have = ", ".join(present) if present else "none (only methods without object costs)"
            raise InputError(f"--costs {costs!r}: no stored trial used it; providers: {have}")
        return costs
    runs = store.runs()
    if runs:
        return str(runs[-1].arguments.get("costs", ""))
    kinds = sorted({t.key.costs for t in trials} - {""})
    if len(kinds) > 1:
        raise InputError(f"trials with several cost providers ({', '.join(kinds)}); pick --costs")
    return kinds[0] if kinds else ""


def choose_config(store: ResultStore, trials: Sequence[StoredTrial], config: str | None) -> str:
    """The config id to report: given, else the latest bench run's, else the newest row's."""
    present = {config_id(t.config) for t in trials}
    if config is not None:
        if trials and config not in present:
            have = ", ".join(sorted(present))
            raise InputError(
                f"--config {literal(config)}: no stored trial used it; configs: {have}"
            )
        return config
    runs = store.runs()
    if runs and "config" in runs[-1].arguments:
        latest = config_id(runs[-1].arguments["config"])
        if latest in present or not trials:
            return latest
    if not trials:
        return UNRECORDED
    return config_id(max(trials, key=lambda t: t.finished_at).config)


def select_trials(trials: Iterable[StoredTrial], costs: str, config: str | None = None):
    """The newest row per (scene, method, seed) whose costs are `costs` or none at all, and
    whose config id is `config` (any, for None).

    Older rows of the same trial (another config hash, from before a change) stay in the
    database but are not reported.
    """
    newest: dict[tuple[str, str, int], StoredTrial] = {}
    for t in trials:
        if t.key.costs not in ("", costs):
            continue
        if config is not None and config_id(t.config) != config:
            continue
        k = (t.key.scene, t.key.method, t.key.seed)
        if k not in newest or t.finished_at > newest[k].finished_at:
            newest[k] = t
    return [newest[k] for k in sorted(newest)]


@dataclass(frozen=True)
class ConfigSummary:
    """The config a table used, in words, and the other configs the store holds."""

    id: str
    words: str  # "defaults" or the changed fields
    others: tuple[tuple[str, int], ...]  # (config id, stored trials) of the other configs

    def lines(self) -> list[str]:
        out = [f"Config `{self.id}`: {self.words}."]
        if self.others:
            listed = ", ".join(f"`{i}` ({n} trials)" for i, n in self.others)
            out.append(
                f"The store also holds trials of other configs, not in this table: {listed} "
                "(`impact report DIR --config ID`)."
            )
        return out


def summarise_config(every: Sequence[StoredTrial], chosen: str) -> ConfigSummary:
    config = next((t.config for t in every if config_id(t.config) == chosen), None)
    counts: dict[str, int] = {}
    for t in every:
        i = config_id(t.config)
        if i != chosen:
            counts[i] = counts.get(i, 0) + 1
    return ConfigSummary(chosen, describe_config(config), tuple(sorted(counts.items())))
