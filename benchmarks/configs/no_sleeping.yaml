# Objects never sleep (impact lets objects at rest sleep until touched; docs/architecture.md,
# "The simulated world"): `impact bench --config benchmarks/configs/no_sleeping.yaml`
# re-measures a table with the physics of the revisions before that setting.
sim:
  sleep_threshold: null
