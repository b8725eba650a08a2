"""The solvers: time integration (:mod:`.simulate`), steady state (:mod:`.steady`, with the cable
shooting start of :mod:`.shooting`), linearisation (:mod:`.linearize`), modes (:mod:`.modes`) and
the kernel warm-up (:mod:`.warmup`)."""
