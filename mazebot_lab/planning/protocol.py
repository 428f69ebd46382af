"""The planner protocol of ``planner=process``: one JSON request on stdin, one reply on stdout.

Request: ``{"width": W, "height": H, "start": v, "target": v, "neighbours": [[v, ...], ...]}``
with v = y * width + x and ``neighbours[v]`` the open neighbours of v, in increasing order.
Reply: ``{"path": [v, ...]}``, the vertices from start to target inclusive.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np
import scipy.sparse

from mazebot_lab.errors import InvalidPlanError
from mazebot_lab.planning.adjacency import Adjacency


def neighbours_of(adjacency: Adjacency) -> list[list[int]]:
    """Each vertex's open neighbours, from a dense or a scipy.sparse adjacency matrix."""
    if scipy.sparse.issparse(adjacency):
        csr: Any = scipy.sparse.csr_matrix(adjacency)  # scipy.sparse is untyped
        csr.eliminate_zeros()
        csr.sort_indices()
        indptr, indices = csr.indptr.tolist(), csr.indices.tolist()
        return [indices[indptr[v] : indptr[v + 1]] for v in range(csr.shape[0])]
    return [np.flatnonzero(row).tolist() for row in np.asarray(adjacency)]


def encode_request(adjacency: Adjacency, width: int, start: int, target: int) -> bytes:
    n = int(adjacency.shape[0])
    request = {
        "width": width,
        "height": n // width,
        "start": start,
        "target": target,
        "neighbours": neighbours_of(adjacency),
    }
    return json.dumps(request, separators=(",", ":")).encode()


def adjacency_from_request(request: dict[str, Any], sparse: bool) -> Adjacency:
    """The matrix a Python routine receives, rebuilt from a request (the same one the maze
    gives: uint8, symmetric)."""
    neighbours: list[list[int]] = request["neighbours"]
    n = len(neighbours)
    rows = np.repeat(np.arange(n), [len(ns) for ns in neighbours])
    cols = np.fromiter((v for ns in neighbours for v in ns), dtype=np.int64, count=len(rows))
    if sparse:
        data = np.ones(len(rows), dtype=np.uint8)
        return scipy.sparse.csr_matrix((data, (rows, cols)), shape=(n, n))
    dense = np.zeros((n, n), dtype=np.uint8)
    dense[rows, cols] = 1
    return dense


def decode_reply(stdout: bytes) -> object:
    """The reply's ``path`` (checked against the maze afterwards by validate_plan)."""
    text = stdout.decode(errors="replace").strip()
    if not text:
        raise InvalidPlanError('the planner wrote no reply on stdout (expected {"path": [...]})')
    try:
        reply = json.loads(text)
    except (ValueError, RecursionError):  # RecursionError: nested beyond the parser's depth
        short = text if len(text) <= 40 else text[:37] + "..."
        raise InvalidPlanError(
            f'the planner\'s reply {short!r} is not JSON (expected {{"path": [...]}})'
        ) from None
    if not isinstance(reply, dict) or "path" not in reply:
        raise InvalidPlanError(
            f'the planner\'s reply is a JSON {type(reply).__name__} without "path" '
            '(expected {"path": [...]})'
        )
    return reply["path"]
