from hitogata.console import entry

entry()
