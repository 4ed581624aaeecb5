"""The traction-free tail of the top face (and a free bottom face whole), condensed out of the contact search.

Beyond the observed region (x > observe, where a contact is an error) and a margin, the top face is
traction-free whatever the trial contact set, so its equations (``kernels.surfaces``: the block-tridiagonal
system A_k x_{k-1} + B_k x_k + C_k x_{k+1} = d_k in x_k = (u_k, w_k), d_k = -body_k) are the same in every trial
and every step; only d changes, with the interior. On the tail [M, m) (m: the face nodes the solve moves) the
solution is affine in the head's last node:

    x_k = T_k + S_k x_{M-1},      k = M .. m-1,

with S (2 x 2 a node: the tail's response to x_{M-1}, through A_M) fixed by the matrix, and T (the tail solved
with x_{M-1} = 0) fixed by the step's d, not by the trial set. The head's last equation then closes the search's
solve exactly:

    A_{M-1} x_{M-2} + (B_{M-1} + C_{M-1} S_M) x_{M-1} = d_{M-1} - C_{M-1} T_M,

so the one-block search solves and tests only [0, M), and after it writes the tail from T, S and x_{M-1}.

T is found by a partitioned solve over many threads (no block-wide barrier): the tail is cut into P chunks of
about equal length; each chunk is solved on its own (``y = K_c^-1 d_c``, one thread a chunk, from its block LU
factors set up here), so that x_c = y_c - V_c x_{a-1} - W_c x_b, with the chunk's responses V_c, W_c to its two
outside neighbours x_{a-1} (the previous chunk's last node; x_{M-1} = 0 for T) and x_b (the next chunk's first;
the fixed node m for the last chunk, whose value is in d). Written for the chunks' end nodes, that is a linear
system R z = g on z = (first, last node of each chunk), g = y at those nodes, whose matrix is fixed: its inverse
is set up here, and z = R^-1 g is one parallel product. Then T_k = y_k - V_k l_{c-1} - W_k f_{c+1} (l, f: the
chunk ends' values in z), and T_M = f_0. All of it in float64. A free bottom, which no contact touches, is
condensed whole the same way (head 0, S = 0: T is its solution).

Everything here is set-up (numpy); the step's work is ``kernels.surfaces.tail_chunks`` and ``tail_interfaces``
before the search, ``tail_write`` (the bottom's, before it), then the top tail's write from its x_{M-1} and its
test, ``kernels.contact.tail_test`` (and ``tail_close``), after it.
"""

from __future__ import annotations

import numpy as np

__all__ = ["FaceTail", "tail_start", "TAIL_MARGIN", "MAX_CHUNKS", "CHUNK_NODES"]

TAIL_MARGIN = 2  # nodes between the last node within observe and the tail: the head holds every node a contact
# can reach and its neighbour (the stress test of a contact node reads its neighbours)
MAX_CHUNKS = 256  # chunks of the partitioned solve at most (R^-1 is (4 P)^2 float64: 8 MiB at 256)
CHUNK_NODES = 8  # nodes a chunk at least (fewer chunks on short tails): a thread's recurrence is its chunk's
# length, the interfaces' product grows as the chunks squared; the contact step, side by side with 4, 8 and 16
# (docs/performance.md, the twelfth session's section): 8 faster than 16 at 2e5 and 1e6 points in both precisions
# layout of FaceTail.coef[t, :]: the factors of the chunk's block LU, its responses and S, each a row-major 2 x 2
G, BINV, C_, V, W, S = 0, 4, 8, 12, 16, 20
MASK = 24  # then the right-hand side's factor for u and w (0 for a prescribed component, whose value is 0)
COEF = 26


def tail_start(x: np.ndarray, observe: float) -> int:
    """M: the first node of the tail, TAIL_MARGIN nodes past the last node with x <= observe."""
    return int(np.searchsorted(x, observe, side="right")) + TAIL_MARGIN


class FaceTail:
    """The set-up of the condensed tail [head, m) of a face: ``coef`` (per tail node, ``COEF`` float64), the
    chunks (``starts``, P + 1 node offsets from ``head``: chunk c is [floor(c n / P), floor((c + 1) n / P)), so
    that a kernel finds a node's chunk by arithmetic, ``surfaces.tail_chunk``) and ``rinv`` (R^-1,
    4P x 4P; P: as many chunks of at least ``chunk_nodes`` nodes as fit, at most MAX_CHUNKS), from the face's
    band (``Solver._band[side]``, float64) and the widths. ``head`` = 0: the whole face (a free bottom, which no contact touches: T is its solution, S = 0), with ``fixed`` = the components of node
    0 that are prescribed (the axis' or mirror's u; both on a full-width grid's fixed first node), held at 0."""

    def __init__(self, band: np.ndarray, head: int, m: int, fixed: tuple = (False, False),
                 chunk_nodes: int = CHUNK_NODES):
        n = m - head
        if chunk_nodes < 2:
            raise ValueError(f"chunk_nodes = {chunk_nodes} is out of range: allowed >= 2")
        if head == 1 or n < 2 * chunk_nodes:
            raise ValueError(f"tail [{head}, {m}) is too short to condense: allowed head = 0 or >= 2 and at least "
                             f"{2 * chunk_nodes} nodes")
        self.head, self.m, self.nodes = head, m, n
        p = self.chunks = max(1, min(MAX_CHUNKS, n // chunk_nodes))
        self.starts = (np.arange(p + 1) * n) // p  # chunk c: tail nodes [starts[c], starts[c+1]), chunk_nodes+ each
        # the tail's blocks (the coupling to the fixed node m removed: its value is in d)
        k = np.arange(head, m)
        blk = lambda d: np.stack([np.stack([band[k, 6 * o + 3 * c + d] for c in (0, 1)], -1)  # noqa: E731
                                  for o in (0, 1)], -2)
        a, b, c = blk(0), blk(1), blk(2)
        c[-1] = 0.0
        mask = np.ones((n, 2))
        if head == 0:  # node 0 has no left neighbour; a prescribed component: an identity row, its column dropped
            a[0] = 0.0
            for comp in (0, 1):
                if fixed[comp]:
                    b[0][comp, :], b[0][:, comp], c[0][comp, :], a[1][:, comp] = 0.0, 0.0, 0.0, 0.0
                    b[0][comp, comp] = 1.0
                    mask[0, comp] = 0.0
        self.a_head = a[0].copy()  # A_M: the coupling to x_{M-1}
        coef = np.zeros((n, COEF))
        gs = np.zeros((n, 2, 2))
        binv = np.zeros((n, 2, 2))
        for lo, hi in zip(self.starts[:-1], self.starts[1:]):  # block LU of each chunk: B'_k = B_k - G_k C_{k-1}
            binv[lo] = np.linalg.inv(b[lo])
            for t in range(lo + 1, hi):
                gs[t] = a[t] @ binv[t - 1]
                binv[t] = np.linalg.inv(b[t] - gs[t] @ c[t - 1])
        self._gs, self._binv, self._c = gs, binv, c
        vv = np.zeros((n, 2, 2))
        ww = np.zeros((n, 2, 2))
        for ci, (lo, hi) in enumerate(zip(self.starts[:-1], self.starts[1:])):
            r = np.zeros((hi - lo, 2, 2))
            r[0] = a[lo]  # V_c = K_c^-1 [A_a; 0; ...]
            vv[lo:hi] = self.chunk_solve(lo, hi, r)
            r = np.zeros((hi - lo, 2, 2))
            if ci < p - 1:
                r[-1] = c[hi - 1]  # W_c = K_c^-1 [0; ...; C_{b-1}]
            ww[lo:hi] = self.chunk_solve(lo, hi, r)
        # R z = g, z = (f_0, l_0, f_1, l_1, ...): f_c + V_c,first l_{c-1} + W_c,first f_{c+1} = y_c,first (and
        # the same for the last node), l_{-1} = x_{M-1}, f_P = 0
        rr = np.eye(4 * p)
        for ci, (lo, hi) in enumerate(zip(self.starts[:-1], self.starts[1:])):
            for e, t in ((0, lo), (1, hi - 1)):
                row = 4 * ci + 2 * e
                if ci > 0:
                    rr[row:row + 2, 4 * (ci - 1) + 2:4 * (ci - 1) + 4] += vv[t]
                if ci < p - 1:
                    rr[row:row + 2, 4 * (ci + 1):4 * (ci + 1) + 2] += ww[t]
        rinv = np.linalg.inv(rr)
        # S: x_tail for d = 0 and x_{M-1} = unit (each column): y = 0, g = 0; l_{-1} = e enters chunk 0's rows
        g = np.zeros((4 * p, 2))
        g[0:2] = -vv[self.starts[0]]
        g[2:4] = -vv[self.starts[1] - 1]
        z = rinv @ g
        ss = np.zeros((n, 2, 2))
        for ci, (lo, hi) in enumerate(zip(self.starts[:-1], self.starts[1:])):
            left = np.eye(2) if ci == 0 else z[4 * (ci - 1) + 2:4 * (ci - 1) + 4]
            right = z[4 * (ci + 1):4 * (ci + 1) + 2] if ci < p - 1 else np.zeros((2, 2))
            ss[lo:hi] = -vv[lo:hi] @ left - ww[lo:hi] @ right
        for at, blocks in ((G, gs), (BINV, binv), (C_, c), (V, vv), (W, ww), (S, ss)):
            coef[:, at:at + 4] = blocks.reshape(n, 4)
        coef[:, MASK:MASK + 2] = mask
        self.coef, self.rinv = coef, rinv

    def chunk_solve(self, lo: int, hi: int, r: np.ndarray) -> np.ndarray:
        """K_c^-1 r for the chunk of tail nodes [lo, hi) (r: one 2-vector or 2 x 2 block a node), from its factors:
        forward r'_k = r_k - G_k r'_{k-1}, back y_k = B'_k^-1 (r'_k - C_k y_{k+1}): what ``tail_chunks`` does."""
        y = np.array(r, dtype=np.float64)
        for t in range(lo + 1, hi):
            y[t - lo] = y[t - lo] - self._gs[t] @ y[t - lo - 1]
        y[hi - 1 - lo] = self._binv[hi - 1] @ y[hi - 1 - lo]
        for t in range(hi - 2, lo - 1, -1):
            y[t - lo] = self._binv[t] @ (y[t - lo] - self._c[t] @ y[t + 1 - lo])
        return y

    def solve(self, d: np.ndarray, x_head: np.ndarray) -> np.ndarray:
        """The tail's x (n x 2) for right-hand sides d (n x 2, the fixed node's coupling included) and x_{M-1}:
        the device's partitioned solve done in numpy (for the tests)."""
        p = self.chunks
        d = d * self.coef[:, MASK:MASK + 2]
        y = np.zeros_like(d, dtype=np.float64)
        for lo, hi in zip(self.starts[:-1], self.starts[1:]):
            y[lo:hi] = self.chunk_solve(lo, hi, d[lo:hi])
        g = np.concatenate([np.r_[y[lo], y[hi - 1]] for lo, hi in zip(self.starts[:-1], self.starts[1:])])
        z = self.rinv @ g
        vv = self.coef[:, V:V + 4].reshape(-1, 2, 2)
        ww = self.coef[:, W:W + 4].reshape(-1, 2, 2)
        ss = self.coef[:, S:S + 4].reshape(-1, 2, 2)
        x = np.empty_like(y)
        for ci, (lo, hi) in enumerate(zip(self.starts[:-1], self.starts[1:])):
            left = z[4 * (ci - 1) + 2:4 * (ci - 1) + 4] if ci > 0 else np.zeros(2)
            right = z[4 * (ci + 1):4 * (ci + 1) + 2] if ci < p - 1 else np.zeros(2)
            x[lo:hi] = y[lo:hi] - vv[lo:hi] @ left - ww[lo:hi] @ right
        return x + ss @ x_head
