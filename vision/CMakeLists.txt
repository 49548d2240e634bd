# LED tracker, table calibration, camera capture, synthetic frames (OpenCV stays inside here).
hilstation_library(vision ${OpenCV_LIBS})
