"""Chapter 3's multiagent systems, before HiTAB (dissertation lines 334-894).

They share nothing with HiTAB's training: this package imports no other hitab package but
:mod:`hitab.errors`, and only the experiments and the command line import it. Modules:

- :mod:`~hitab.prior.cto`: cooperative target observation with tunably decentralised K-means,
  hill-climbing and their combination (section 3.1, Tables 3.1-3.3), with the compiled planners
  in :mod:`~hitab.prior.planners`;
- :mod:`~hitab.prior.favors`: favors between agents under flexible reciprocal altruism
  (section 3.2, Eq. 3.1, Figures 3.6-3.10);
- :mod:`~hitab.prior.ccea`: cooperative coevolution with lenient evaluation and the four test
  functions of Tables 3.4-3.7 (section 3.3.2);
- :mod:`~hitab.prior.lmrl`: lenient multiagent reinforcement learning (Algorithm 1), plain RL,
  FMQ and an evolutionary learner in the Climb and Penalty games of Tables 3.9 and 3.10
  (sections 3.3.3-3.3.4).
"""
