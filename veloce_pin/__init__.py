"""veloce_pin: dynamics, identification and model-based control of the VELOCE parallel robot.

Specification: H. Saied et al., "Actuator and Friction Dynamics Formulation in Control of PKMs:
From Design to Real-Time Experiments", IROS 2018. Equation numbers in docstrings refer to it.
"""

__version__ = "0.1.0"
