# A planar five-bar of the tests (tests/test_registry.py registers it from a temporary folder).
control_period: {value: 1.0e-3, unit: s, source: "ours (test robot)", placeholder: true}
