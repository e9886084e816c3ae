"""The kitchen world (paper Fig. 5): PyBullet scene, a registered robot (default: the Panda)
on a mobile base, constraints and generators. The only package of shycobra that imports PyBullet (through ``bullet``)."""
