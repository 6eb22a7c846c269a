# The shorter-shanks teacher (configs/teacher_shanks.yaml, policies/teacher_shanks) trained on
# with the clearance paid for squared: toe_clearance_l2 at -7.5 in place of toe_clearance_l1
# at -5. The linear term pays every wearer alike for a millimetre of lift, and that teacher
# lifted every wearer's impaired toe 1-2 mm (the hip paying for it) while the OpenSim body's,
# whose reference passes 4 mm over the floor, still fell. At -7.5 the squared term pays at
# 10 mm (where the trained wearers' toes pass) what the linear one paid, and 2.2 times that
# at 4 mm. The same wearers and budget as the shorter-shanks teacher's.
#   python train.py --config configs/teacher_squared.yaml --out runs/teacher_squared
extends: teacher_shanks.yaml
name: teacher_squared

env:
  reward:
    weights:
      toe_clearance_l1: 0.0
      toe_clearance_l2: -7.5

train:
  init_from: policies/teacher_shanks
  init_model: final
