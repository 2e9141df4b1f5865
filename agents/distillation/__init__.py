"""The minimum-time optimizer distilled into an SB3 actor (``distill``: DAgger on its labels), then
fine-tuned on the optimality score (``finetune``: ARS)."""
