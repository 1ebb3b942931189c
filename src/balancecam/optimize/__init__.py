"""Optimal balancing-cam design: convex bound (:mod:`.bound`), CasADi NLP (:mod:`.nlp`), sweeps."""
