"""The simulated world: what stands in for a robot, its sensors and the building.

``sim.robot``       the simulated robot (routes driven, laser, PD person following, RGB-D view)
``sim.synth``       generated RGB-D frames with a laser dot, and laser scans with people
``sim.placesynth``  generated floor plans, place frames and tours (paper 001's input)

Imported by the application (``semmap``), the tests and the benchmarks; never by the
parts (``kb``, ``grammars``, ``ontology``, ``perception``, ``mapping``), which run on a
real robot's data as well (``tests/test_layout.py`` holds to that).
"""
