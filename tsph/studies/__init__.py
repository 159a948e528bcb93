"""Studies built on runs: parameter sweeps (`sweep`), side-by-side comparisons (`compare`),
the benchmark and its report (`bench`, `report`) and the stability matrix (`stress`).
They call the core (case -> particles -> solver -> probes -> outputs); the core never imports them."""
