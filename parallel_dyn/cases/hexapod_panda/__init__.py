"""The macro-mini manipulator: example-robot-data's Panda on the Gough-Stewart platform
(models/hexapod_panda): redundancy resolution, the arm's reaction on the hexapod, the base-motion
compensation experiment."""
