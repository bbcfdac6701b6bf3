"""Cameras: stereo calibration from boards, calibration files (OpenCV YAML, Middlebury) and
disparity against a ground truth.

May import the core types only.
"""
