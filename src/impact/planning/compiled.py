"""The contact-aware A*'s search loop, compiled (numba, compiled on first use and cached).

`astar._Search.run` hands the loop here: pops, the stale and closed checks, the
arrangement's h, the goal test, and every Move and Rotate successor with its relaxation
(paper Sec. IV-B-2: g(s') = g(s) + C(a) + P(s')). What needs Python, or is rare, returns
to it as an event and the loop resumes where it stopped: an arrangement whose tables are
not built (`NEED_TABLES`), a state beside a pushable object (`PUSH`: `_Search.pushes`
makes the successors, `relax_batch` queues them in order), a goal whose last descent must
be checked (`GOAL_CHECK`), every 512th expansion for the wall-clock cap (`TIME`), and room
for the queue (`GROW`). The arithmetic and the order of every queued entry are those of the
Python loop it replaced (kept as the oracle of `tests/planning/test_astar_compiled.py`), so
the plans are the same to the bit: the queue orders entries by (f, -g, tie) with a unique
tie, so any binary heap pops them in heapq's order.

A state is one int: ((a x bins + b) x n + i x ny + j), a the arrangement id, b the yaw
bin, n = nx x ny. The search's nodes live in flat arrays, found through an open-addressing
table from state to node; an arrangement's tables sit in slots of 3D arrays. No numba typed
containers: they compile in every process, about a second.
"""

from __future__ import annotations

import numpy as np

from impact.robot.compiled import jit

# Events `search_loop` returns.
EMPTY, FOUND, BUDGET, NEED_TABLES, GOAL_CHECK, TIME, PUSH, GROW = range(8)
# Where `search_loop` resumes (ctr[PHASE]): pop the next entry; the popped state's h (its
# arrangement's tables now built); count the expansion (its goal refused); its successors.
POP, H, COUNT, SUCCESSORS = range(4)
# Slots of the counters array `ctr` and the floats array `fl`.
SIZE, TIE, EXPANSIONS, NODES, PHASE, CURRENT, BUILT, ARG = CTR_SLOTS = range(8)
CUR_F, CUR_G = FL_SLOTS = range(2)
# Slots of the integer parameters `ip`.
N, BINS, MAX_ROT, RULE, USE_DRAG, USE_DEPTH, LANDING, STEPS_LEFT, PER_ARR, MARGIN = IP_SLOTS = (
    range(10)
)
# Slots of the float parameters `fp`.
LAMBDA_R, PUSH_FLOOR = FP_SLOTS = range(2)
# The arrays' types, which `warm` must pass as a search does: the queue (f, -g, tie, node);
# per node its state, g, closed, pushes id, parent, kind, C(a), P(s), push action id; per
# table slot P(s), the push mask, the gripper's depth, the drag mask (bins, n) and the
# cost-to-go (n,).
HEAP_DTYPES = (np.float64, np.float64, np.int64, np.int64)
NODE_DTYPES = (np.int64, np.float64, np.bool_, np.int64, np.int64, np.int64, np.float64,
               np.float64, np.int64)  # fmt: skip
TABLE_DTYPES = (np.float64, np.int64, np.int32, np.uint8, np.float64)
# Node kinds (how the node was last reached).
SOURCE, MOVE, ROTATE, PUSHED = range(4)
# `move_contact` rules.
BRUSH, NO_DEEPER, LEAVE = range(3)


@jit
def _less(hf, hg, ht, x, y):
    """Entry x before entry y. Ties in f go to the deeper node (larger g, so smaller -g):
    the same optimum, far fewer expansions on the plateaus a grid with many equal-cost
    paths has; then the earlier queued."""
    if hf[x] != hf[y]:
        return hf[x] < hf[y]
    if hg[x] != hg[y]:
        return hg[x] < hg[y]
    return ht[x] < ht[y]


@jit
def _swap(heap, x, y):
    hf, hg, ht, hn = heap
    hf[x], hf[y] = hf[y], hf[x]
    hg[x], hg[y] = hg[y], hg[x]
    ht[x], ht[y] = ht[y], ht[x]
    hn[x], hn[y] = hn[y], hn[x]


@jit
def heap_push(heap, ctr, f, neg_g, node):
    """Queue (f, -g, tie, node) with the next tie."""
    hf, hg, ht, hn = heap
    ctr[TIE] += 1
    k = ctr[SIZE]
    ctr[SIZE] = k + 1
    hf[k], hg[k], ht[k], hn[k] = f, neg_g, ctr[TIE], node
    while k > 0:
        up = (k - 1) >> 1
        if not _less(hf, hg, ht, k, up):
            break
        _swap(heap, k, up)
        k = up


@jit
def _heap_pop(heap, ctr):
    """Move the least entry to the slot past the heap's end and return that slot."""
    hf, hg, ht = heap[0], heap[1], heap[2]
    last = ctr[SIZE] - 1
    ctr[SIZE] = last
    _swap(heap, 0, last)
    k = 0
    while True:
        left = 2 * k + 1
        if left >= last:
            break
        best = left
        if left + 1 < last and _less(hf, hg, ht, left + 1, left):
            best = left + 1
        if not _less(hf, hg, ht, best, k):
            break
        _swap(heap, k, best)
        k = best
    return last


_MIX = np.uint64(0x9E3779B97F4A7C15)  # Fibonacci hashing: a slot is the top bits of key x _MIX


@jit
def _find(keys, s):
    """Where state `s` is in the open-addressing table `keys` (-1 marks free), or the free
    position it would take; the table is never more than half full."""
    mask = len(keys) - 1
    bits = np.uint64(64 - _log2(len(keys)))
    k = np.int64((np.uint64(s) * _MIX) >> bits)
    while keys[k] != -1 and keys[k] != s:
        k = (k + 1) & mask
    return k


@jit
def _log2(n):
    b = 0
    while (1 << b) < n:
        b += 1
    return b


@jit
def rehash(keys, vals, new_keys, new_vals):
    """Move every entry of one state -> node table into a larger, empty one."""
    for k in range(len(keys)):
        if keys[k] != -1:
            at = _find(new_keys, keys[k])
            new_keys[at], new_vals[at] = keys[k], vals[k]


@jit
def _h_of(s, pid, slot_of, can_push, ctg, h_rel, ip, fp):
    """h of state s with pushes `pid`: the arrangement's own h once its cost-to-go is
    known (`_Search.arrangement_h`), else the relaxed h (the search tightens it at the pop)."""
    at = s % ip[N]
    slot = slot_of[s // (ip[N] * ip[BINS])]
    if slot < 0:
        return h_rel[at]
    stay = ctg[slot, at]
    if not can_push[pid]:
        return stay
    relaxed = h_rel[at]
    bound = relaxed + fp[PUSH_FLOOR]
    low = stay if stay <= bound else bound
    return relaxed if relaxed >= low else low


@jit
def _new_node(s, at, state, closed, keys, vals, ctr):
    """A node for state `s`, open, entered at table position `at` (from `_find`)."""
    node = ctr[NODES]
    ctr[NODES] = node + 1
    keys[at], vals[at] = s, node
    state[node], closed[node] = s, False
    return node


@jit
def _relax(s2, step, pid, kind, c, p, aux, gs, cur, heap, nodes, keys, vals, ctr, slot_of,
           can_push, ctg, h_rel, ip, fp):  # fmt: skip
    """The Python loop's relaxation of one successor: queue it when it is not closed and
    this way to it is cheaper by more than 1e-12 and its h is finite."""
    state, g, closed, meta, parent, kinds, cs, ps, auxs = nodes
    g2 = gs + step
    at = _find(keys, s2)
    node = vals[at] if keys[at] == s2 else -1
    if node >= 0:
        if closed[node] or not g2 < g[node] - 1e-12:
            return
    elif not g2 < np.inf:
        return
    h2 = _h_of(s2, pid, slot_of, can_push, ctg, h_rel, ip, fp)
    if h2 == np.inf:
        return
    if node < 0:
        node = _new_node(s2, at, state, closed, keys, vals, ctr)
    g[node], parent[node], meta[node] = g2, cur, pid
    kinds[node], cs[node], ps[node], auxs[node] = kind, c, p, aux
    heap_push(heap, ctr, g2 + h2, -g2, node)


@jit
def relax_batch(succ, steps, pids, c_a, p_s, aux, fl, hf, hg, ht, hn, state, g, closed, meta,
                parent, kinds, cs, ps, auxs, keys, vals, ctr, slot_of, can_push, ctg, h_rel,
                ip, fp):  # fmt: skip
    """Relax the current state's Push successors, in order (room already made). The arrays
    come one by one, not in tuples: numba types a tuple argument in Python at every call."""
    heap = (hf, hg, ht, hn)
    nodes = (state, g, closed, meta, parent, kinds, cs, ps, auxs)
    cur, gs = ctr[CURRENT], fl[CUR_G]
    for k in range(len(succ)):
        _relax(succ[k], steps[k], pids[k], PUSHED, c_a[k], p_s[k], aux[k], gs, cur, heap,
               nodes, keys, vals, ctr, slot_of, can_push, ctg, h_rel, ip, fp)  # fmt: skip


@jit
def seed(s0, g0, pid, hf, hg, ht, hn, state, g, closed, meta, parent, kinds, cs, ps, auxs,
         keys, vals, ctr, h_rel, ip):  # fmt: skip
    """Queue a start state with its g, as the Python loop did: f = g0 + the relaxed h."""
    heap = (hf, hg, ht, hn)
    at = _find(keys, s0)
    node = vals[at] if keys[at] == s0 else _new_node(s0, at, state, closed, keys, vals, ctr)
    g[node], parent[node], meta[node] = g0, -1, pid
    kinds[node], cs[node], ps[node], auxs[node] = SOURCE, 0.0, 0.0, -1
    heap_push(heap, ctr, g0 + h_rel[s0 % ip[N]], -g0, node)


@jit
def search_loop(hf, hg, ht, hn, state, g, closed, meta, parent, kinds, cs, ps, auxs, keys,
                vals, ctr, fl, slot_of, can_push, p_tab, near_tab, depth_tab,
                drag_tab, ctg, offsets, move_c, h_rel, goal, ip, fp):  # fmt: skip
    """Run the search from where `ctr[PHASE]` says until an event (module docstring).

    The queue (f, -g, tie, node), the nodes' arrays and the state -> node table (twice as
    long as the nodes' arrays), one by one; per table slot (the first axis) P(s) (bins, n),
    the push mask (bins, n), the gripper's depth (bins, n), the drag mask (bins, n) and the
    cost-to-go (n,); the 8 neighbours' flat offsets and C(a) = λ_m x length, in
    NEIGHBOURS' order."""
    heap = (hf, hg, ht, hn)
    nodes = (state, g, closed, meta, parent, kinds, cs, ps, auxs)
    n, bins = ip[N], ip[BINS]
    rule, use_drag, use_depth = ip[RULE], ip[USE_DRAG], ip[USE_DEPTH]
    inf = np.inf
    while True:
        phase = ctr[PHASE]
        if phase == POP:
            if ctr[SIZE] == 0:
                return EMPTY
            if ctr[SIZE] + ip[MARGIN] > len(heap[0]) or ctr[NODES] + ip[MARGIN] > len(g):
                return GROW
            k = _heap_pop(heap, ctr)
            f, neg_g, node = heap[0][k], heap[1][k], heap[3][k]
            gs = -neg_g
            if closed[node] or gs > g[node] + 1e-12:
                continue
            ctr[CURRENT] = node
            fl[CUR_F], fl[CUR_G] = f, gs
            ctr[PHASE] = phase = H
        cur = ctr[CURRENT]
        s = state[cur]
        at = s % n
        b = (s // n) % bins
        a = s // (n * bins)
        if phase == H:
            slot = slot_of[a]
            if slot < 0:
                ctr[ARG] = a
                return NEED_TABLES
            f, gs = fl[CUR_F], fl[CUR_G]
            h_s = _h_of(s, meta[cur], slot_of, can_push, ctg, h_rel, ip, fp)
            if ctr[EXPANSIONS] + ip[PER_ARR] * ctr[BUILT] >= ip[STEPS_LEFT]:
                return BUDGET
            if h_s == inf:
                closed[cur] = True
                ctr[PHASE] = POP
                continue
            if gs + h_s > f + 1e-9:
                heap_push(heap, ctr, gs + h_s, -gs, cur)
                ctr[PHASE] = POP
                continue
            closed[cur] = True
            ctr[PHASE] = COUNT
            if goal[b, at]:
                return GOAL_CHECK if ip[LANDING] else FOUND
            phase = COUNT
        if phase == COUNT:
            ctr[EXPANSIONS] += 1
            ctr[PHASE] = SUCCESSORS
            if ctr[EXPANSIONS] % 512 == 0:
                return TIME
        # SUCCESSORS: the Moves and Rotates of the current state, then its Pushes in Python.
        slot = slot_of[a]
        table = p_tab[slot]
        depth = depth_tab[slot]
        drag = drag_tab[slot]
        gs, pid = fl[CUR_G], meta[cur]
        d0 = depth[b, at] if use_depth else 0
        leave = rule == LEAVE and d0 > 0
        for k in range(8):
            to = at + offsets[k]
            p = table[b, to]
            if p == inf:
                continue
            if use_drag and (drag[b, to] >> k) & 1:
                continue
            if use_depth:
                d = depth[b, to]
                if d > d0 or (leave and d == d0):
                    continue
            _relax(s + offsets[k], move_c[k] + p, pid, MOVE, move_c[k], p, -1, gs, cur,
                   heap, nodes, keys, vals, ctr, slot_of, can_push, ctg, h_rel, ip, fp)  # fmt: skip
        if bins > 1:
            for sign in (1, -1):
                d_turn = d0
                for k in range(1, ip[MAX_ROT] + 1):
                    b2 = (b + sign * k + bins) % bins
                    p = table[b2, at]
                    if p == inf:
                        break
                    if use_depth:
                        d = depth[b2, at]
                        if d > d_turn or (leave and d == d_turn):
                            break
                        d_turn = d
                    s2 = (a * bins + b2) * n + at
                    _relax(s2, fp[LAMBDA_R] + p, pid, ROTATE, fp[LAMBDA_R], p, -1, gs, cur,
                           heap, nodes, keys, vals, ctr, slot_of, can_push, ctg, h_rel,
                           ip, fp)  # fmt: skip
        ctr[PHASE] = POP
        if near_tab[slot, b, at] != 0 and can_push[pid]:
            return PUSH


KERNELS = (search_loop, seed, relax_batch, rehash)


def warm() -> None:
    """Load every kernel here for the argument types `astar._Loop` passes (compiling it on
    a machine's first run): a bench worker does it once, so the trials it forks inherit
    them. Each call returns at once (an empty queue, an empty batch, an empty table)."""
    i8, f8, b1 = np.int64, np.float64, np.bool_
    heap = tuple(np.zeros(1, t) for t in HEAP_DTYPES)
    nodes = tuple(np.zeros(1, t) for t in NODE_DTYPES)
    keys, vals = np.full(2, -1, i8), np.zeros(2, i8)
    ctr, fl = np.zeros(len(CTR_SLOTS), i8), np.zeros(len(FL_SLOTS))
    slot_of, flags = np.full(1, -1, i8), np.zeros(1, b1)
    *per_bin, per_cell = TABLE_DTYPES
    tables = (*(np.zeros((1, 1, 1), t) for t in per_bin), np.zeros((1, 1), per_cell))
    moves, h_rel, goal = (np.zeros(8, i8), np.zeros(8, f8)), np.zeros(1), np.zeros((1, 1), b1)
    ip, fp = np.ones(len(IP_SLOTS), i8), np.zeros(len(FP_SLOTS))
    search_loop(*heap, *nodes, keys, vals, ctr, fl, slot_of, flags, *tables, *moves,
                h_rel, goal, ip, fp)  # fmt: skip
    empty_i, empty_f = np.zeros(0, i8), np.zeros(0, f8)
    relax_batch(empty_i, empty_f, empty_i, empty_f, empty_f, empty_i, fl, *heap, *nodes, keys,
                vals, ctr, slot_of, flags, tables[4], h_rel, ip, fp)  # fmt: skip
    seed(0, 0.0, 0, *heap, *nodes, keys, vals, ctr, h_rel, ip)
    rehash(keys, vals, np.full(4, -1, i8), np.zeros(4, i8))
