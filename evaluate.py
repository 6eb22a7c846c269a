"""Evaluation CLI (``python evaluate.py RUN_DIR ...``): arrives with the training issue.

The PPO pipeline (issue 4) is not built yet (the environment is: ``exo_rl/ExoAssist-v0``);
until it is, this command says so and exits with status 2 rather than pretending to evaluate.
"""

import sys

if __name__ == "__main__":
    print(
        "evaluate.py: evaluation is not available yet: the PPO pipeline is open issue 4 "
        "(the environment is exo_rl/ExoAssist-v0). Run `bash run.sh` for the paper analysis.",
        file=sys.stderr,
    )
    sys.exit(2)
