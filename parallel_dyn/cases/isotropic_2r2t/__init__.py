"""Book chapter 3 (known from its preface only): structure synthesis of uncoupled and fully-isotropic 2R2T
parallel robots with reciprocal screw theory (`synthesis`, on the core's `parallel_dyn.screws`), the two
robots it yields (models/isotropic_2r2t, models/uncoupled_2r2t; closed forms in `analytic`) and the
experiment of the report (`experiment`)."""
