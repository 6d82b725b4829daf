"""The procedural object factory: part-labelled synthetic objects and simulated captures of them.

Modules (import them directly; this package imports nothing heavy):

- :mod:`grasp.objects.parts`: part ``ROLES`` (handle, working, opening, body) and the part table;
- :mod:`grasp.objects.primitives`: closed, outward-oriented, part-labelled solids (numpy only);
- :mod:`grasp.objects.families`: the shape families, one module per family, and ``BUILDERS``;
- :mod:`grasp.objects.catalog`: the 75 TaskGrasp classes as parameter ranges, ``make_instance``;
- :mod:`grasp.objects.mesh`: solids -> one open3d mesh, triangle areas, surface samples;
- :mod:`grasp.objects.views`: fused multi-view depth captures, pictures, tabletop scenes;
- :mod:`grasp.objects.toys`: the small toy set (mug, knife, spatula, pan) for tests and benches.
"""
