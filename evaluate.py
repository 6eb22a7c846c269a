"""Evaluation CLI (``python evaluate.py RUN_DIR ...``): arrives with the training issue.

The environment (issue 3) and the PPO pipeline (issue 4) are not built yet; until they are,
this command says so and exits with status 2 rather than pretending to evaluate.
"""

import sys

if __name__ == "__main__":
    print(
        "evaluate.py: evaluation is not available yet: the assist environment and the PPO "
        "pipeline are open issues 3 and 4. Run `bash run.sh` for the paper analysis.",
        file=sys.stderr,
    )
    sys.exit(2)
