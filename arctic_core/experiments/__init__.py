"""The paper's four experiments: synthetic MIQP generator, runners, results, figures and report."""
