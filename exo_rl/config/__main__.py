"""``python -m exo_rl.config FILE [--set KEY=VALUE ...]``: a run configuration, resolved.

Loads the file as :func:`exo_rl.config.loader.load_run_config` does (``extends``, overrides,
checks) and prints every key as YAML (:func:`exo_rl.config.loader.dump_run_config`), or the
problems on stderr and exit status 2.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from exo_rl.config.loader import ConfigError, dump_run_config, load_run_config


def main(argv: Sequence[str] | None = None) -> int:
    """Prints a configuration file resolved (``python -m exo_rl.config``).

    Args:
        argv: command-line arguments (without the program name); None: ``sys.argv[1:]``.

    Returns:
        The exit status: 0, or 2 for a bad configuration (its message on stderr).
    """
    parser = argparse.ArgumentParser(
        prog="python -m exo_rl.config",
        description="Check a run configuration and print it resolved (every key, as YAML).",
    )
    parser.add_argument("config", help="YAML run configuration, e.g. configs/base.yaml")
    parser.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override one key, e.g. --set ppo.learning_rate=1e-4 (repeatable)",
    )
    args = parser.parse_args(argv)
    try:
        config = load_run_config(args.config, args.overrides)
    except ConfigError as error:
        print(error, file=sys.stderr)
        return 2
    sys.stdout.write(dump_run_config(config))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
