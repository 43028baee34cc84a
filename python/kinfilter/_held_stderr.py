"""What the process writes to its stderr descriptor, held back for a while: the lines C++
libraries write from their own threads (MediaPipe's set-up, OpenCV's backends) reach fd 2 past
Python's ``sys.stderr``, so only the descriptor itself can be held."""

from __future__ import annotations

import os
import sys
import tempfile
from typing import Callable


class HeldStderr:
    """From its making until ``release``, fd 2 (Python's stderr and every library's) goes to a
    temporary file; ``release(keep)`` restores it and writes out the held lines ``keep`` keeps
    (all by default). Releasing twice does nothing."""

    def __init__(self) -> None:
        sys.stderr.flush()  # what Python wrote before belongs to the terminal
        self._saved = os.dup(2)
        self._held = tempfile.TemporaryFile()
        os.dup2(self._held.fileno(), 2)

    def release(self, keep: Callable[[str], bool] = lambda line: True) -> None:
        if self._saved is None:
            return
        sys.stderr.flush()  # what Python buffered while held belongs to the held part
        os.dup2(self._saved, 2)
        os.close(self._saved)
        self._saved = None
        self._held.seek(0)
        lines = self._held.read().decode(errors="replace").splitlines(keepends=True)
        self._held.close()
        sys.stderr.write("".join(line for line in lines if keep(line)))
        sys.stderr.flush()
