"""Training CLI (``python train.py --config configs/X.yaml``): arrives with the training issue.

The PPO pipeline (issue 4) is not built yet (the environment is: ``exo_rl/ExoAssist-v0``);
until it is, this command says so and exits with status 2 rather than pretending to train.
"""

import sys

if __name__ == "__main__":
    print(
        "train.py: training is not available yet: the PPO pipeline is open issue 4 "
        "(the environment is exo_rl/ExoAssist-v0). Run `bash run.sh` for the paper analysis.",
        file=sys.stderr,
    )
    sys.exit(2)
