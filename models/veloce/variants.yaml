# Extra URDFs generated from veloce.urdf.xacro: output name -> xacro args.
# veloce_simplified: the book's Assumption 2 (massless bars, forearm masses lumped at the bar ends).
veloce_simplified: {simplified: "true"}
