from rtraj_cli.cli.start import main

main()
