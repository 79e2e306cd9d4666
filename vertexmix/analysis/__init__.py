"""Analysis of tissues and trajectories: demixing (DP, clusters), structure (g(r), xi) and
transport (MSD, D_eff, t_1/2). Functions take plain arrays so that tissues from microscopy
(Voronoi tessellations of nuclei) are analysed by the same code as simulations.
"""

from .mixing import (
    Clusters,
    demixing_baseline,
    demixing_by_type,
    demixing_parameter,
    find_clusters,
    local_demixing,
    neighbor_counts,
    random_demixing,
)
from .structure import PairCorrelation, average, decay_length, fit_envelope, pair_correlation

__all__ = [
    "Clusters", "PairCorrelation", "average", "decay_length", "demixing_baseline",
    "demixing_by_type", "demixing_parameter", "find_clusters", "fit_envelope", "local_demixing",
    "neighbor_counts", "pair_correlation", "random_demixing",
]
