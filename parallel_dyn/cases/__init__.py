"""The book's robots, one package each: what is special about a robot (its closed forms, the book's
models and protocols, its experiments and report sections, its benchmarks), beside its data in
models/<robot>/. Each package is named by its robot's robot.yaml (`case:`) and reached through the
registry; the core (everything outside cases/) names no robot."""
