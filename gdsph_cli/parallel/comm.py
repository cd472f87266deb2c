"""The communicator: mpi4py's COMM_WORLD under mpiexec, a one-rank stand-in otherwise.

A serial run is one rank of the same code path (brief): every collective the solver and the
driver use exists on `SerialComm` with the meaning it has for one rank. mpi4py is imported
only when the process was started by an MPI launcher, so a plain `gdsph run` neither needs
nor initialises MPI.
"""
from __future__ import annotations

import os

import numpy as np

_LAUNCHER_VARS = ("PMI_RANK", "PMI_SIZE", "PMIX_RANK", "OMPI_COMM_WORLD_SIZE", "MPI_LOCALNRANKS",
                  "HYDI_CONTROL_FD")


def launched_by_mpi() -> bool:
    return any(v in os.environ for v in _LAUNCHER_VARS)


class SerialComm:
    rank = 0
    size = 1
    is_mpi = False

    def allreduce_sum(self, x):
        return x

    def allreduce_max(self, x):
        return x

    def allreduce_min(self, x):
        return x

    def bcast(self, x, root=0):
        return x

    def allgather(self, x):
        return [x]

    def gather(self, x, root=0):
        return [x]

    def barrier(self):
        pass

    def alltoallv(self, send: np.ndarray, counts: np.ndarray) -> np.ndarray:
        """Rows of `send` grouped by destination, counts[d] rows to rank d; returns the rows
        received, grouped by source rank."""
        return send.copy()

    def alltoall_counts(self, counts: np.ndarray) -> np.ndarray:
        return np.asarray(counts).copy()

    def allgatherv_rows(self, a: np.ndarray) -> np.ndarray:
        return np.ascontiguousarray(a).copy()

    def gatherv_rows(self, a: np.ndarray, root=0):
        return a

    def scatterv_rows(self, rows, counts, root=0):
        """Rank r receives counts[r] consecutive rows of `rows` (given on root)."""
        return rows

    def split(self, color: int):
        """The sub-communicator of the ranks with the same ``color`` (rank order kept)."""
        return self

    def abort(self, code=1):
        os._exit(code)


class MPIComm(SerialComm):
    is_mpi = True

    def __init__(self, c=None):
        from mpi4py import MPI
        self.MPI = MPI
        self.c = MPI.COMM_WORLD if c is None else c
        self.rank = self.c.Get_rank()
        self.size = self.c.Get_size()

    def allreduce_sum(self, x):
        return self._reduce(x, self.MPI.SUM)

    def allreduce_max(self, x):
        return self._reduce(x, self.MPI.MAX)

    def allreduce_min(self, x):
        return self._reduce(x, self.MPI.MIN)

    def _reduce(self, x, op):
        if isinstance(x, np.ndarray):
            out = np.empty_like(x)
            self.c.Allreduce(np.ascontiguousarray(x), out, op=op)
            return out
        return self.c.allreduce(x, op=op)

    def bcast(self, x, root=0):
        return self.c.bcast(x, root=root)

    def allgather(self, x):
        return self.c.allgather(x)

    def gather(self, x, root=0):
        return self.c.gather(x, root=root)

    def barrier(self):
        self.c.Barrier()

    def alltoall_counts(self, counts):
        counts = np.ascontiguousarray(counts, dtype=np.int64)
        out = np.empty_like(counts)
        self.c.Alltoall(counts, out)
        return out

    def alltoallv(self, send, counts):
        """Exchange rows of a 2D float64/int64 array (bit-exact: raw bytes are moved)."""
        send = np.ascontiguousarray(send)
        counts = np.asarray(counts, dtype=np.int64)
        rcounts = self.alltoall_counts(counts)
        row = int(np.prod(send.shape[1:], dtype=np.int64)) * send.dtype.itemsize
        recv = np.empty((int(rcounts.sum()),) + send.shape[1:], dtype=send.dtype)
        sb = send.view(np.uint8).reshape(-1)
        rb = recv.view(np.uint8).reshape(-1)
        sc = counts * row
        rc = rcounts * row
        sd = np.concatenate([[0], np.cumsum(sc)[:-1]])
        rd = np.concatenate([[0], np.cumsum(rc)[:-1]])
        self.c.Alltoallv([sb, (sc, sd), self.MPI.BYTE], [rb, (rc, rd), self.MPI.BYTE])
        return recv

    def allgatherv_rows(self, a):
        """Every rank's rows of `a` concatenated in rank order, on every rank (bit-exact)."""
        a = np.ascontiguousarray(a)
        n = np.array(self.c.allgather(a.shape[0]), dtype=np.int64)
        row = int(np.prod(a.shape[1:], dtype=np.int64)) * a.dtype.itemsize
        counts = n * row
        disp = np.concatenate([[0], np.cumsum(counts)[:-1]])
        out = np.empty((int(n.sum()),) + a.shape[1:], dtype=a.dtype)
        self.c.Allgatherv(a.view(np.uint8).reshape(-1),
                          [out.view(np.uint8).reshape(-1), (counts, disp), self.MPI.BYTE])
        return out

    def gatherv_rows(self, a, root=0):
        """Concatenate every rank's rows of `a` on `root` (rank order); None elsewhere."""
        a = np.ascontiguousarray(a)
        n = self.c.gather(a.shape[0], root=root)
        row = int(np.prod(a.shape[1:], dtype=np.int64)) * a.dtype.itemsize
        sb = a.view(np.uint8).reshape(-1)
        if self.rank == root:
            counts = np.array(n, dtype=np.int64) * row
            disp = np.concatenate([[0], np.cumsum(counts)[:-1]])
            out = np.empty((int(sum(n)),) + a.shape[1:], dtype=a.dtype)
            self.c.Gatherv(sb, [out.view(np.uint8).reshape(-1), (counts, disp), self.MPI.BYTE],
                           root=root)
            return out
        self.c.Gatherv(sb, None, root=root)
        return None

    def scatterv_rows(self, rows, counts, root=0):
        counts = np.asarray(self.c.bcast(np.asarray(counts, dtype=np.int64)
                                         if self.rank == root else None, root=root))
        meta = self.c.bcast((rows.shape[1:], rows.dtype.str) if self.rank == root else None,
                            root=root)
        shape, dt = meta
        dt = np.dtype(dt)
        row = int(np.prod(shape, dtype=np.int64)) * dt.itemsize
        out = np.empty((int(counts[self.rank]),) + tuple(shape), dtype=dt)
        rb = out.view(np.uint8).reshape(-1)
        if self.rank == root:
            rows = np.ascontiguousarray(rows)
            c = counts * row
            disp = np.concatenate([[0], np.cumsum(c)[:-1]])
            self.c.Scatterv([rows.view(np.uint8).reshape(-1), (c, disp), self.MPI.BYTE], rb,
                            root=root)
        else:
            self.c.Scatterv(None, rb, root=root)
        return out

    def split(self, color: int):
        return MPIComm(self.c.Split(int(color), self.rank))

    def abort(self, code=1):
        self.c.Abort(code)


_COMM = None


def get_comm():
    global _COMM
    if _COMM is None:
        _COMM = MPIComm() if launched_by_mpi() else SerialComm()
    return _COMM
