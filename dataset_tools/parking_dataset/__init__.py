"""Tools to record, validate and publish expert parking demonstrations as a LeRobotDataset v3."""
