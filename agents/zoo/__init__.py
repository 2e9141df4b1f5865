"""From scratch with rl_zoo3: its runs scored on both suites and the best seed shipped (``ship``)."""
