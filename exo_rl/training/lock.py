"""A run folder claimed by one writer at a time.

:class:`RunLock` holds an operating-system lock on ``RUN_DIR/.lock`` (the ``filelock`` package:
``flock`` on Linux and macOS, ``LockFileEx`` on Windows) for as long as a training session
writes into the folder. The operating system releases it when the process ends, however it
ends, so a killed run never blocks the next one. The holder writes who it is into the file, and
a second writer is refused with that: its process id, host, start time and command.
"""

from __future__ import annotations

import json
import os
import socket
import time
from pathlib import Path
from types import TracebackType

from filelock import FileLock, Timeout

from exo_rl.training.run_folder import TrainingError

LOCK_FILE = ".lock"


class RunLock:
    """The claim of one process on a run folder (a context manager).

    Args:
        run_dir: the run folder (it must exist).
        command: the command line that claims it, written for whoever is refused.
    """

    def __init__(self, run_dir: Path, command: str) -> None:
        self.path = Path(run_dir) / LOCK_FILE
        self.command = command
        self._lock = FileLock(str(self.path), timeout=0)

    def __enter__(self) -> RunLock:
        try:
            self._lock.acquire()
        except Timeout:
            raise TrainingError(
                f"{self.path.parent} is in use by another training session ({self.holder()}); "
                "wait for it to end, or use another --out"
            ) from None
        except OSError as error:
            raise TrainingError(f"{self.path}: cannot create the lock file: {error}") from error
        holder = {
            "pid": os.getpid(),
            "host": socket.gethostname(),
            "started": time.strftime("%Y-%m-%d %H:%M:%S %Z"),
            "command": self.command,
        }
        self.path.write_text(json.dumps(holder))
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self._lock.release()

    def holder(self) -> str:
        """Who holds the lock, as its holder wrote it (or what could be read)."""
        try:
            entry = json.loads(self.path.read_text())
            return (
                f"process {entry['pid']} on {entry['host']}, started {entry['started']}: "
                f"{entry['command']}"
            )
        except (OSError, ValueError, KeyError, TypeError):
            return "a process that has not written its name yet"
