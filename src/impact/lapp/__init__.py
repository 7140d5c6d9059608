"""LAPP baseline (Xie et al.): language-conditioned collision function; extra `impact[lapp]`."""
