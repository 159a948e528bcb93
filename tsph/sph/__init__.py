"""The SPH solver on Taichi: the particle state (`state`), stage I's neighbours (`neighbours`,
`grid`), stage II's force pass and its terms (`forces`, `equations`, `kernel`, `eos`), the
boundary models (`boundary`), bed friction (`friction`), the wave maker's motion (`wavemaker`),
stage III's integrators (`integrators`), and the step loop that composes them (`solver`)."""
