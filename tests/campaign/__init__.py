"""The randomized bad-input campaign of the command line (see tests/test_cli_campaign.py)."""
