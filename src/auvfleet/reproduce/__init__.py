"""Reproduce the paper's experiments over many seeds, resumably, locally or on Dask.

``auvfleet reproduce EXPERIMENT`` (:func:`~auvfleet.reproduce.run.reproduce`) turns each
experiment of the paper's §6 into a sweep of independent tasks
(:mod:`~auvfleet.reproduce.tasks`), stores each finished task as its own file
(:mod:`~auvfleet.reproduce.store`), runs the missing ones in worker processes or on a Dask
cluster (:mod:`~auvfleet.reproduce.engine`), and writes tables as CSV, figures and a
report (:mod:`~auvfleet.reproduce.experiments`, :mod:`~auvfleet.reproduce.figures`,
:mod:`~auvfleet.reproduce.report`).
The reliability campaign's missions on random scenes run through the same store and
engine (:mod:`~auvfleet.reproduce.campaign`).
"""
