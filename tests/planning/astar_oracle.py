"""The A*'s search loop as it was in Python, before `planning.compiled`: the oracle the
compiled loop is checked against (`test_astar_compiled.py`), and the successor function the
Dijkstra checks of `test_astar.py` walk. Frozen: the arithmetic and the order in which
entries are queued are what the compiled loop must reproduce; change both together."""

from __future__ import annotations

import heapq
import math
import time

from impact.planning.astar import _Search
from impact.planning.types import PlanResult, PlanStatus


class PythonLoopSearch(_Search):
    """`_Search` with the Python loop and successor function."""

    def _h_for(self, s, pushes) -> float:
        """h of a new state: `arrangement_h` once its arrangement's cost-to-go is known,
        else the relaxed h (the search tightens it when it pops the state)."""
        if s[3] in self._cost_to_go:
            return self.arrangement_h(s, pushes)
        return self.h[s[0] * self.ny + s[1]]

    def _loop(self, planner: str, sources, pushes0: tuple) -> PlanResult:
        g: dict = {}
        parent: dict = {}
        meta: dict = {}
        heap = []
        tie = 0
        for s0, g0 in sources:
            g[s0], parent[s0], meta[s0] = g0, None, pushes0
            tie += 1
            heap.append((g0 + self.h[s0[0] * self.ny + s0[1]], -g0, tie, s0))
        heapq.heapify(heap)
        goal, ny = [a.ravel().tolist() for a in self.L.goal], self.ny
        inf = math.inf
        # Ties in f go to the deeper node (larger g): same optimum, far fewer expansions
        # on the plateaus a grid with many equal-cost paths has.
        expansions = 0
        closed = set()
        budget = self.problem.budget
        # Counted work, not time, ends a search (`Budget.steps`): the same plan on any machine.
        steps_left = budget.steps - self.spent
        per_arrangement, built = budget.arrangement_steps, self._placements
        while heap:
            f, neg_g, _, s = heapq.heappop(heap)
            gs = -neg_g
            if s in closed or gs > g[s] + 1e-12:
                continue
            # The state was queued with the relaxed h when its arrangement was new; the
            # arrangement's own h may be larger (or infinite). Re-queue with it.
            h_s = self.arrangement_h(s, meta[s])
            # Counted at every pop, since popping a state of a new arrangement builds its
            # tables; the expansions include the one before this pop (`steps`, inline on
            # the hot path).
            if expansions + per_arrangement * len(built) >= steps_left:
                self.ran_out = "steps"  # `plan` says which limit it was
                return self._result(planner, PlanStatus.BUDGET_EXHAUSTED, expansions)
            if h_s == inf:
                closed.add(s)
                continue
            if gs + h_s > f + 1e-9:
                tie += 1
                heapq.heappush(heap, (gs + h_s, neg_g, tie, s))
                continue
            closed.add(s)
            i, j, b, _ = s
            if goal[b][i * ny + j] and (self.landing is None or self._lands(s)):
                return self._found(planner, s, _chain(parent, s), expansions)
            expansions += 1
            if expansions % 512 == 0 and time.perf_counter() - self.t0 > budget.time_s:
                self.ran_out = "time"
                return self._result(planner, PlanStatus.BUDGET_EXHAUSTED, expansions)
            for s2, step_cost, action, pushes in self.successors(s, meta[s]):
                g2 = gs + step_cost
                # A closed state keeps the path it was expanded with: h depends on whether a
                # push is left, which the state key does not hold, so a cheaper arrival with
                # fewer pushes left must not rewrite the parents its successors already use.
                if s2 not in closed and g2 < g.get(s2, inf) - 1e-12:
                    h2 = self._h_for(s2, pushes)
                    if h2 == inf:
                        continue
                    g[s2] = g2
                    parent[s2] = (s, action, step_cost)
                    meta[s2] = pushes
                    tie += 1
                    heapq.heappush(heap, (g2 + h2, -g2, tie, s2))
        return self._result(
            planner,
            PlanStatus.NO_PATH,
            expansions,
            message="every reachable placement was searched",
        )

    def successors(self, s, pushes):
        i, j, b, a = s
        cfg = self.cfg
        table, near = self.placements(a)
        here = table[b]
        at = i * self.ny + j
        inf = math.inf
        # move_contact: "no_deeper" and "leave" limit how Moves and Rotates touch objects.
        rule = cfg.move_contact if self.n_obj else "brush"
        depth = self.depths(a) if rule != "brush" else None
        d0 = depth[b][at] if depth is not None else 0
        leave = rule == "leave" and d0 > 0  # touching: only moves that take the gripper off
        drag = self.drags(a)[b] if self.drag_cells > 0 else None
        for n, (off, di, dj, c) in enumerate(self._offsets):
            p = here[at + off]
            if p == inf:
                continue
            if drag is not None and drag[at + off] >> n & 1:
                continue  # the object it touches, dragged along, would meet what it must not
            if depth is not None:
                d = depth[b][at + off]
                if d > d0 or (leave and d == d0):
                    continue
            yield (i + di, j + dj, b, a), c + p, ("move", c, p), pushes
        bins = cfg.yaw_bins
        if bins > 1:
            for sign in (1, -1):
                d_turn = d0
                for k in range(1, min(cfg.max_rotate_bins, bins // 2) + 1):
                    b2 = (b + sign * k) % bins
                    p = table[b2][at]
                    if p == inf:
                        break  # the turn sweeps through this yaw: larger turns are blocked too
                    if depth is not None:
                        d = depth[b2][at]
                        if d > d_turn or (leave and d == d_turn):
                            break  # the turn swings the gripper into (or along) an object
                        d_turn = d
                    yield (i, j, b2, a), cfg.lambda_r + p, ("rotate", cfg.lambda_r, p), pushes
        beside = near[b][at]
        if beside and self.opts.allow_push and sum(pushes) < cfg.max_pushes:
            yield from self.pushes(s, pushes, beside)


def _chain(parent: dict, s) -> list[tuple]:
    chain = []
    while parent[s] is not None:
        prev, action, _ = parent[s]
        chain.append((prev, action, s))
        s = prev
    chain.reverse()
    return chain
