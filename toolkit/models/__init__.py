"""Chapter 2, the learned models of the paper's section 2.1, trained on the world's datasets.

pointnet     a tiny PointNet++ (farthest point sampling, ball query, set abstraction)
networks     e(x), e_Z, the relation predictor p_rho and the MDN prior pi (RelationPrior),
             and the scene discriminator f (Discriminator)
batches      training examples: dataset scenes -> model-frame clouds and targets
train        the training loop (resumable, seeded) and the checkpoints it writes
thresholds   p_rho's per-predicate decision thresholds, tuned on validation scenes
metrics      F1, ROC AUC and the scores the model card and Table 2 report
checkpoint   save and load (weights_only), and load_models for the shipped ones
"""

from ..exports import exports

__all__, __getattr__ = exports(
    __name__,
    {
        "checkpoint": ("load_models", "model_paths"),
        "networks": ("Discriminator", "RelationPrior", "mdn_log_prob", "mdn_sample"),
        "pointnet": ("PointNet2",),
    },
)
