"""The embedding search: levels 1 and 2 on the connection graph, then level 3 where they found nothing."""

from __future__ import annotations

from modcad.configuration.configuration import Configuration
from modcad.embedding.embedding import Embedding, connection_embeddings, connection_graph
from modcad.embedding.kinematic import general_embeddings


def embed(sub: Configuration, design: Configuration, *, exact: bool = False) -> tuple[Embedding, ...]:
    """Every embedding of ``sub`` in ``design``, one per set of design modules (the exact one when
    several share a set, and a level-3 one only where levels 1 and 2 find none), in the order of the
    design's modules. ``exact`` keeps level 1 only (see :mod:`modcad.embedding.embedding`)."""
    if sub.module_count > design.module_count:
        return ()
    design_graph = connection_graph(design)
    found = connection_embeddings(sub, design, design_graph, exact=exact)
    whole = sub.module_count == design.module_count and found  # the only set there is, already found
    if not exact and not whole:
        for embedding in general_embeddings(sub, design, design_graph, set(found)):
            found[frozenset(embedding.modules.values())] = embedding
    position = design.module_index
    return tuple(sorted(found.values(), key=lambda e: sorted(position[m] for m in e.modules.values())))
