"""Ride comfort as a method, for every study that rides: the ISO 2631-1 and Sperling weightings
(:mod:`.weighting`), the indices of a PSD or of a record with their confidence over samples (:mod:`.indices`)
and the validity rule of a spectral estimate (:mod:`.verdict`).
"""
