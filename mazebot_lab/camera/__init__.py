"""The overhead camera: a renderer of the kit, the maze and pose extractor, calibration."""
