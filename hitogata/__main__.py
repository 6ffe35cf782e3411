from hitogata.cli import entry

entry()
