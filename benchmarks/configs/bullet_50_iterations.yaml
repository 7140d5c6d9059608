# Bullet's default solver iterations (impact runs 20; docs/architecture.md, "The simulated
# world"): `impact bench --config benchmarks/configs/bullet_50_iterations.yaml` re-measures a
# table with the physics of earlier revisions' solver setting.
sim:
  solver_iterations: 50
