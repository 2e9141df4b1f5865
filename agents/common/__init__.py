"""What the pipelines share: the hyperparameter files and their readers (``hyperparams``), the
normalisation folded into a network (``fold``) and the records a run writes (``records``)."""
