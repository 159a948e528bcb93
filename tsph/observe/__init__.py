"""What a run watches while it goes, from host snapshots of the particle state: the probes
(gauges, fronts, run-up, profiles: `probes`), the blow-up guard (`guard`) and the snapshots
saved to re-run the probes afterwards (`snapshots`)."""
