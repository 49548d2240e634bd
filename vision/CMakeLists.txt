# LED tracker, table calibration, camera capture, synthetic frames (OpenCV stays inside here).
hilstation_library(vision hilstation_timing ${OpenCV_LIBS})
