"""Formal reductions with witness maps both ways (the 3-SAT to MUFPP-S reduction of the Appendix)."""
