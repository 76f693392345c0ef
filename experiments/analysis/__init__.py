"""Analysis of a stored run: statistics, per-group summaries, the paper's claims judged on them
and their posterior-predictive probabilities over a run of posterior draws.
May import experiments.batch, .trial, .config, .metrics, .errors, .paper_reference."""
