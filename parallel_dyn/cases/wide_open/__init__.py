"""The Wide-Open 3-RRPS robot (book chapter 5, spec 03-05): closed-form IK, FK and Jacobian, the
fracture-reduction sequence, inverse dynamics along it, and the task-space sliding-mode experiment."""
