# Registry entry of the macro-mini manipulator (see parallel_dyn/registry.py); numbers in params.yaml.
doc: "macro-mini: example-robot-data's Panda arm on the Gough-Stewart platform (composed by xacro from the installed package)"
case: parallel_dyn.cases.hexapod_panda
packages: [example-robot-data]
experiments:
  macro-mini:
    module: parallel_dyn.cases.hexapod_panda.experiment
    title: "Macro-mini: example-robot-data's Panda on the Gough-Stewart, tool tracking while the hexapod compensates a base motion"
