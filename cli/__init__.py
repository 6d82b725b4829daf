"""The ``tog`` command line: a thin click layer over the ``kg`` and ``grasp`` libraries."""
