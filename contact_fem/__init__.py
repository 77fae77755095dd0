"""contact_fem: axisymmetric finite-element solutions of the Hertz and Cattaneo-Mindlin problems."""
