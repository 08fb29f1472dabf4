"""Predicted ride comfort of candidate seat motions (for a planner), with no ROS import."""

from seat_occupant_sim.prediction.predict import (CandidateComfort, COMFORT_LOCATIONS,
                                                  Prediction, predict_comfort, PredictionError)

__all__ = ['COMFORT_LOCATIONS', 'CandidateComfort', 'Prediction', 'PredictionError',
           'predict_comfort']
