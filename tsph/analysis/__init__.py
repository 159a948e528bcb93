"""What a run's records are judged against and how: laboratory benchmarks and their metrics
(`benchmarks`), the published references and the validation a run reports (`validation`), run-up
references and per-wave maxima (`runup`), incident and reflected waves (`reflection`)."""
