"""Model assembly: the extensible tether (:mod:`.extensible`), the inextensible chain (:mod:`.chain`),
physical parameters from the scenario (:mod:`.parameters`), end forces and the lift check."""
