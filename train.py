"""Training CLI (``python train.py --config configs/X.yaml``): arrives with the training issue.

The environment (issue 3) and the PPO pipeline (issue 4) are not built yet; until they are,
this command says so and exits with status 2 rather than pretending to train.
"""

import sys

if __name__ == "__main__":
    print(
        "train.py: training is not available yet: the assist environment and the PPO pipeline "
        "are open issues 3 and 4. Run `bash run.sh` for the paper analysis.",
        file=sys.stderr,
    )
    sys.exit(2)
