"""tog's grasp layer: conventions, an antipodal 6-DOF sampler, scene preprocessing, pictures.

Modules (import them directly; this package imports nothing heavy):

- :mod:`grasp.geometry`: gripper frame (approach +x, closing y), :class:`HandGeometry`, transforms;
- :mod:`grasp.sampler`: ``sample_grasps(cloud, n=600, seed=0)`` and ``select(poses, k)``;
- :mod:`grasp.scene`: reading clouds, voxel down-sampling, table removal, DBSCAN, object choice;
- :mod:`grasp.mesh_checks`: collision-free / antipodal checks of grasps against a mesh;
- :mod:`grasp.render`: PNG pictures of grasps (open3d offscreen or matplotlib);
- :mod:`grasp.synthetic`: part-labelled synthetic objects (mug, knife, spatula, pan).
"""
