# Registry entry of CENTAUROB (see parallel_dyn/registry.py); numbers in params.yaml.
doc: biped with two 6-UPS hexapod legs and C-shaped feet, book ch. 4 (project's own numbers, spec 03-05)
case: parallel_dyn.cases.centaurob
# no task workspace: the hip pose does not fix the free foot (12 actuators, a 6-D task)
experiments:
  centaurob-stairs:
    module: parallel_dyn.cases.centaurob.walk_experiment
    title: "CENTAUROB: quasi-static walks on flat, rough, obstacle, straight and circular stairs (book ch. 4, our numbers)"
