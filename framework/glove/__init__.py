"""Pisa/IIT SoftHand data-glove sensorisation and calibration (thesis section 5.4)."""
