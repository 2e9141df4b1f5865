"""The classical laws' gains tuned on the validation suite (``tune``)."""
