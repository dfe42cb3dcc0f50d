"""What a connection is designed for: sites and their sea states, long-term extremes, fatigue.

Owns site records and scatter tables, joint sea-state models and environmental contours
(``site``), the limiting wave steepness and contours truncated at it (``steepness``), the record
bootstrap of the joint model (``record_bootstrap``), the long-term and contour analyses of the
N-year load (``long_term``), fatigue
damage (``fatigue``) and its long-term sum over a site's sea states (``fatigue_long_term``). Imports the layers below it (physics, simulation, dataset, analysis);
campaigns and the CLI import it.
"""
