"""A real PostgreSQL server shared by two worker processes, one of them killed mid-trial.

The server is Debian's PostgreSQL (scripts/setup.sh installs it), started in a temporary
folder on a free port and stopped at the end. Two ``sweep.py`` processes run one study on it;
once one of them has a trial with a checkpoint, it gets SIGKILL. The other goes on; Optuna's
heartbeat finds the killed trial, fails it and queues it again, and the retry resumes the
killed trial's folder from its checkpoint. Every trial is recorded once, no trial runs twice,
the study ends with no trial left running, and running the command again runs nothing.
"""

from __future__ import annotations

import glob
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import textwrap
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import optuna
import pytest
from conftest import ROOT
from optuna.trial import TrialState

from exo_rl.training.run_folder import latest_checkpoint

# a grace well above the beat: a trial's beats may come late on 2 busy cores (pytest -n 2)
HEARTBEAT_S, GRACE_S = 2, 15


def _postgres_bin() -> Path | None:
    found = shutil.which("initdb")
    if found:
        return Path(found).resolve().parent
    versions = sorted(glob.glob("/usr/lib/postgresql/*/bin/initdb"))
    return Path(versions[-1]).parent if versions else None


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@contextmanager
def postgres() -> Iterator[str]:
    """A throwaway PostgreSQL server; yields the database URL of an empty database.

    Its folder is a new one under the system's temporary folder (pytest's are private to
    their user, and the server may run as another).
    """
    bindir = _postgres_bin()
    if bindir is None:
        if os.geteuid() != 0:
            pytest.skip("PostgreSQL is not installed: run scripts/setup.sh as root (or apt)")
        pytest.fail("PostgreSQL is not installed although scripts/setup.sh ran as root")
    home = Path(tempfile.mkdtemp(prefix="exo_rl_postgres_"))
    # initdb and postgres refuse to run as root: as root, run them as Debian's postgres user
    prefix = ["runuser", "-u", "postgres", "--"] if os.geteuid() == 0 else []
    if prefix:
        shutil.chown(home, "postgres")
        home.chmod(0o700)
    data, port = home / "data", _free_port()

    def run(*command: str) -> None:
        subprocess.run([*prefix, *command], check=True, capture_output=True, timeout=120)

    ctl = [str(bindir / "pg_ctl"), "-D", str(data)]
    try:
        run(str(bindir / "initdb"), "-D", str(data), "-U", "postgres", "--auth=trust", "-E", "UTF8")
        options = f"-p {port} -k {home} -c listen_addresses=127.0.0.1 -c fsync=off"
        run(*ctl, "-o", options, "-l", str(home / "log"), "-w", "start")
        try:
            host = ["-h", "127.0.0.1", "-p", str(port), "-U", "postgres"]
            run(str(bindir / "createdb"), *host, "sweeps")
            yield f"postgresql://postgres@127.0.0.1:{port}/sweeps"
        finally:
            run(*ctl, "-m", "immediate", "-w", "stop")
    finally:
        shutil.rmtree(home, ignore_errors=True)


def _sweep_config(tmp_path: Path) -> Path:
    """Six trials of the smoke run at 4,096 steps (four checkpoints each)."""
    path = tmp_path / "pg_sweep.yaml"
    path.write_text(
        textwrap.dedent(
            f"""\
            name: pg
            base:
              config: {ROOT / "configs" / "smoke.yaml"}
              set: [train.total_timesteps=4096]
            space:
              ppo.learning_rate: {{type: float, low: 1.0e-4, high: 1.0e-3, log: true}}
            validation: {{seed: 500, episodes: 1}}
            sampler: {{type: random, seed: 1}}
            trials: 6
            heartbeat: {{interval_s: {HEARTBEAT_S}, grace_s: {GRACE_S}, max_retry: 2}}
            """
        )
    )
    return path


def _worker(config: Path, url: str, out: Path, report: Path) -> subprocess.Popen[str]:
    command = [sys.executable, str(ROOT / "sweep.py"), "--config", str(config)]
    command += ["--storage", url, "--out", str(out), "--report", str(report)]
    command += ["--set", "train.vec_env_threads=1", "--set", "train.update_threads=1"]
    return subprocess.Popen(
        command, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )


def _running_with_checkpoint(study: optuna.Study, pid: int) -> optuna.trial.FrozenTrial | None:
    for trial in study.get_trials(states=(TrialState.RUNNING,)):
        if trial.user_attrs.get("worker", "").endswith(f":{pid}"):
            # latest.json names a complete pair (a file being written is not a checkpoint:
            # a kill then leaves a start with no checkpoint, which the retry trains anew)
            if latest_checkpoint(Path(trial.user_attrs["folder"])) is not None:
                return trial
    return None


def test_two_workers_share_a_postgresql_study_and_survive_a_sigkill(tmp_path):
    config = _sweep_config(tmp_path)
    out, report = tmp_path / "sweep", tmp_path / "report"
    with postgres() as url:
        a = _worker(config, url, out, report)
        b = _worker(config, url, out, report)
        killed = None
        deadline = time.monotonic() + 300
        while killed is None and time.monotonic() < deadline:
            time.sleep(0.5)
            assert a.poll() is None, a.communicate()
            try:
                study = optuna.load_study(study_name="pg", storage=url)
            except KeyError:  # not created yet
                continue
            killed = _running_with_checkpoint(study, a.pid)
        assert killed is not None, "worker A never held a trial with a checkpoint"
        a.send_signal(signal.SIGKILL)
        a.wait(timeout=30)
        # B goes on, waits for the killed trial's heartbeat to go stale, and reruns it
        _, err = b.communicate(timeout=600)
        assert b.returncode == 0, err
        trials = optuna.load_study(study_name="pg", storage=url).get_trials()
        # running the command again resumes the finished study: nothing left to run
        again = _worker(config, url, out, report)
        stdout, err = again.communicate(timeout=600)
        assert again.returncode == 0, err
        assert f"{len(trials) - 1} of 6 trials completed or pruned" in stdout
        assert len(optuna.load_study(study_name="pg", storage=url).get_trials()) == len(trials)
    by_state = {s: [t for t in trials if t.state == s] for s in TrialState}
    assert not by_state[TrialState.RUNNING] and not by_state[TrialState.WAITING]
    assert 6 <= len(by_state[TrialState.COMPLETE]) <= 7  # two workers may start the last together
    # the killed trial failed, and its retry completed in the same folder, resumed
    assert [t.number for t in by_state[TrialState.FAIL]] == [killed.number]
    retries = [t for t in trials if t.system_attrs.get("failed_trial") == killed.number]
    assert len(retries) == 1 and retries[0].state == TrialState.COMPLETE
    assert retries[0].params == killed.params
    folder = Path(killed.user_attrs["folder"])
    assert retries[0].user_attrs["folder"] == str(folder)
    commands = (folder / "command.txt").read_text().splitlines()
    assert len(commands) == 2 and commands[1].startswith("resume: python train.py")
    # every trial recorded once and run once: one attempt per trial number, in its folder
    attempts = [
        line.split()[1]
        for path in (out / "trials").glob("*/*/attempts.txt")
        for line in path.read_text().splitlines()
    ]
    assert sorted(map(int, attempts)) == sorted(t.number for t in trials)
    numbers = [t.number for t in trials]
    assert len(set(numbers)) == len(numbers)
    assert (folder / "evaluation" / "metrics.json").is_file()
    assert (report / "best_config.yaml").is_file()
